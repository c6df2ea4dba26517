"""Gesture files: motor programs written as YAML (or JSON) documents.

A gesture file describes a :class:`~asmm.gestures.program.MotorProgram`: a
list of gestures played one after the other, each made of timed targets for
the right hand, the left hand or both.  The format is documented in
``docs/gestures.md``; in short::

    name: figure 11
    gestures:
      - name: right hand forward, palm down, V
        expressivity: calm
        targets:
          - {hand: right, place: chest right far, palm: down, shape: V}

Reading never executes anything: the text is composed into a YAML node tree
with :class:`yaml.SafeLoader`, every node is checked against the format, and
only plain values (strings, numbers, booleans, null, lists and mappings) are
accepted.  Every problem raises :class:`~asmm.errors.GestureFileError` whose
message gives the file, the line and column, the place in the document (e.g.
``gestures[0].targets[1].shape``), what was expected and what was found.
Things that are legal but probably not meant, such as a target out of the
arm's reach, are returned as warnings in the same format.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import os
import re
from pathlib import Path

import numpy as np
import yaml
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, ScalarNode, SequenceNode

from ..errors import GestureFileError, InvalidInputError
from ..kinematics.body import Character
from ..kinematics.hand import FINGER_JOINT_NAMES, FINGER_NAMES, THUMB_JOINT_NAMES
from .program import EXPRESSIVITY_PRESETS, MAX_SECONDS, Expressivity, Gesture, HandTarget, MotorProgram
from .targets import HAND_SHAPES, PALM_ORIENTATIONS, hand_shape, palm_direction, parse_place, place_position

__all__ = ["load_gesture_file", "parse_gesture_text"]

#: Largest gesture file read [bytes]; for text, the largest number of characters.
MAX_FILE_SIZE = 2_000_000
#: Most value checks reading a document may take (each use of an alias counts again): a bound on the work.
MAX_VALUES = 500_000
#: Deepest chain of ``<<`` merge keys followed.
_MAX_MERGE_DEPTH = 32

_TAG = "tag:yaml.org,2002:"
_STR, _INT, _FLOAT, _BOOL, _NULL = (_TAG + t for t in ("str", "int", "float", "bool", "null"))
_SEQ, _MAP, _MERGE, _TIMESTAMP = (_TAG + t for t in ("seq", "map", "merge", "timestamp"))
_ALLOWED_TAGS = frozenset((_STR, _INT, _FLOAT, _BOOL, _NULL, _SEQ, _MAP, _TIMESTAMP))
#: A plain scalar YAML 1.1 leaves as a string but that is a number in JSON (``1e3``).
#: Largest coordinate of a position [m] or palm vector accepted in a file (beyond, a typo, not a place in the room).
MAX_COORDINATE = 100.0
_LEADING_ZERO = re.compile(r"[-+]?0[0-9]")
_NUMBER = re.compile(r"[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?\Z")

_PROGRAM_KEYS = ("name", "gestures")
_GESTURE_KEYS = ("name", "expressivity", "hold", "timeout", "targets")
_TARGET_KEYS = ("hand", "at", "place", "position", "path", "palm", "shape", "sync")
_POINT_KEYS = ("t", "place", "position")
_EXPRESSIVITY_KEYS = ("speed", "tension", "fluidity")
_HANDS = ("right", "left", "both")

_GESTURE_DEFAULTS = {f.name: f.default for f in dataclasses.fields(Gesture) if f.name in ("hold", "timeout")}
_EXPRESSIVITY_DEFAULTS = {f.name: f.default for f in dataclasses.fields(Expressivity)}


def _names(names) -> str:
    return ", ".join(sorted(names, key=str.lower))


_SHAPE_EXPECTED = f"a hand shape (one of {_names(HAND_SHAPES)}) or a mapping of fingers to 4 angles in degrees"
_PALM_EXPECTED = f"a palm orientation (one of {_names(PALM_ORIENTATIONS)}) or a non-zero vector [x, y, z]"
_PLACE_EXPECTED = "a place such as 'chest right near' (a height, a side, a depth)"
_EXPRESSIVITY_EXPECTED = (
    f"an expressivity preset (one of {_names(EXPRESSIVITY_PRESETS)}) "
    f"or a mapping with any of {', '.join(_EXPRESSIVITY_KEYS)}"
)


def load_gesture_file(path, character: Character | None = None) -> tuple[MotorProgram, list[str]]:
    """Read a gesture file (YAML or JSON) into a motor program.

    Parameters
    ----------
    path : str or path-like
        The file, UTF-8 text of at most :data:`MAX_FILE_SIZE` bytes.  Error
        messages name it as given.
    character : Character, optional
        The character whose body the named places are measured on and whose
        arms decide what is in reach; ``Character()`` by default.

    Returns
    -------
    program : MotorProgram
        Named after the file's ``name`` key, or else after the file name
        without its extension.
    warnings : list of str
        Legal but doubtful things (targets out of reach, angles outside the
        joint ranges...), one message each, located like errors.

    Raises
    ------
    GestureFileError
        If the file is missing, unreadable, too large, not UTF-8, not valid
        YAML or does not follow the gesture format.  The message names the
        file, the line and column, the place in the document, what was
        expected and what was found.
    InvalidInputError
        If ``character`` is not a :class:`~asmm.kinematics.body.Character`.
    """
    try:
        source = os.fspath(path)
    except TypeError:
        raise GestureFileError(f"expected the path of a gesture file, got {_short(repr(path))}") from None
    if isinstance(source, bytes):
        source = os.fsdecode(source)
    try:
        with open(source, "rb") as handle:
            data = handle.read(MAX_FILE_SIZE + 1)
    except FileNotFoundError:
        raise GestureFileError(f"{source}: no such gesture file") from None
    except IsADirectoryError:
        raise GestureFileError(f"{source}: expected a gesture file, got a directory") from None
    except PermissionError:
        raise GestureFileError(f"{source}: cannot read the gesture file: permission denied") from None
    except (OSError, ValueError) as error:
        reason = getattr(error, "strerror", None) or str(error)
        raise GestureFileError(f"{source}: cannot read the gesture file: {reason}") from None
    return parse_gesture_text(data, character, source=source, _default_name=Path(source).stem)


def parse_gesture_text(
    text, character: Character | None = None, source: str = "<string>", *, _default_name: str = ""
) -> tuple[MotorProgram, list[str]]:
    """Read the text of a gesture file (YAML or JSON) into a motor program.

    Parameters
    ----------
    text : str or bytes
        The document; bytes must be UTF-8.  At most :data:`MAX_FILE_SIZE`
        characters (bytes).
    character : Character, optional
        The character whose body the named places are measured on and whose
        arms decide what is in reach; ``Character()`` by default.
    source : str
        The name used for the text in messages.

    Returns
    -------
    program : MotorProgram
    warnings : list of str
        Legal but doubtful things, one message each, located like errors.

    Raises
    ------
    GestureFileError
        If the text does not follow the gesture format; the message names the
        source, the line and column, the place in the document, what was
        expected and what was found.  No other exception comes out of a bad
        document.
    InvalidInputError
        If ``character`` is not a :class:`~asmm.kinematics.body.Character`.

    Examples
    --------
    >>> program, warnings = parse_gesture_text('''
    ... gestures:
    ...   - targets:
    ...       - {hand: both, place: chest right far, palm: inward, shape: flat}
    ... ''')
    >>> for target in program.gestures[0].targets:
    ...     print(target.side, target.sync, target.position.round(3), target.label)
    right both-0-0 [0.228 0.455 1.26 ] chest right far, palm inward, flat
    left both-0-0 [-0.228  0.455  1.26 ] chest left far, palm inward, flat
    >>> warnings
    []
    >>> try:
    ...     parse_gesture_text("gestures: []")
    ... except GestureFileError as error:
    ...     print(error)
    <string>, line 1, column 11: gestures: expected a non-empty list of gestures, got an empty list
    """
    if character is None:
        character = Character()
    elif not isinstance(character, Character):
        raise InvalidInputError(f"character must be a Character, got {_short(repr(character))}")
    source = str(source)
    try:
        text = _as_text(text, source)
        return _Reader(text, source, character).program(_default_name)
    except GestureFileError:
        raise
    except RecursionError:
        raise GestureFileError(
            f"{source}: expected a gesture file, got a document nested too deeply to be read"
        ) from None
    except MemoryError:
        raise GestureFileError(f"{source}: expected a gesture file, got a document too large to be read") from None
    except Exception as error:  # a last guard: a bad document must only ever give a GestureFileError
        raise GestureFileError(
            f"{source}: unexpected error while reading the gesture file ({type(error).__name__}: {error})"
        ) from error


# ---------------------------------------------------------------------- text
def _as_text(text, source: str) -> str:
    if isinstance(text, (bytes, bytearray)):
        if len(text) > MAX_FILE_SIZE:
            raise GestureFileError(f"{source}: expected a gesture file of at most {MAX_FILE_SIZE} bytes, got a larger file")
        try:
            return bytes(text).decode("utf-8")
        except UnicodeDecodeError as error:
            before = bytes(text[: error.start])
            line = before.count(b"\n") + 1
            column = len(before[before.rfind(b"\n") + 1:].decode("utf-8", errors="replace")) + 1
            raise GestureFileError(
                f"{source}, line {line}, column {column}: expected UTF-8 text, "
                f"got the byte 0x{text[error.start]:02x} ({error.reason})"
            ) from None
    if not isinstance(text, str):
        raise GestureFileError(f"{source}: expected the text of a gesture file (str), got {type(text).__name__}")
    if len(text) > MAX_FILE_SIZE:
        raise GestureFileError(f"{source}: expected a gesture file of at most {MAX_FILE_SIZE} characters, got more")
    return text


def _short(text: str, limit: int = 60) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _suggest(word, choices) -> str:
    """`` (did you mean 'x'?)`` for a near miss among ``choices``, else ``""``."""
    if not isinstance(word, str):
        return ""
    by_lower = {c.lower(): c for c in choices}
    if word.lower() in by_lower and by_lower[word.lower()] != word:
        return f" (did you mean {by_lower[word.lower()]!r}?)"
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.75)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _fmt(values) -> str:
    return "(" + ", ".join(f"{v:.3g}" for v in values) + ")"


def _mirror_place(text: str) -> str:
    swap = {"right": "left", "left": "right"}
    return " ".join(swap.get(word, word) for word in text.split())


@dataclasses.dataclass
class _Wrist:
    """Where a target sends the wrist, before it is given a side."""

    kind: str  # "place", "position" or "path"
    node: object
    value: object  # place text, array (3,), or list of (t, _Wrist, point node)


class _Reader:
    """Checks a composed document node by node and builds the motor program."""

    def __init__(self, text: str, source: str, character: Character):
        self.text = text
        self.source = source
        self.character = character
        self.warnings: list[str] = []
        self.visited = 0
        self.constructor = SafeConstructor()

    # ------------------------------------------------------------ messages
    def where_text(self, mark) -> str:
        return f"{self.source}, line {mark.line + 1}, column {mark.column + 1}"

    def fail(self, node, where: str, expected: str, got: str | None = None, detail: str | None = None):
        message = f"{self.where_text(node.start_mark)}: {where}: expected {expected}"
        if got is not None:
            message += f", got {got}"
        if detail:
            message += f": {_short(detail, 400)}"
        raise GestureFileError(message)

    def warn(self, node, where: str, message: str):
        self.warnings.append(f"{self.where_text(node.start_mark)}: {where}: {message}")

    def describe(self, node) -> str:
        """What a node is, for "got ..." in messages."""
        if isinstance(node, MappingNode):
            return "a mapping" if node.value else "an empty mapping"
        if isinstance(node, SequenceNode):
            n = len(node.value)
            return "an empty list" if n == 0 else f"a list of {n} item{'s' if n > 1 else ''}"
        if node.tag == _STR:
            return repr(_short(node.value))
        value = _short(node.value)
        if node.tag == _NULL:
            return "nothing (null)" if node.value in ("", "~") else "null" if value == "null" else f"{value} (null)"
        if node.tag == _BOOL:
            return f"{value} (a boolean)"
        if node.tag == _TIMESTAMP:
            return f"{value} (a date)"
        return value

    # ------------------------------------------------------------ reading nodes
    def compose(self):
        """The node tree of the document (None if it is empty), with YAML errors located."""
        loader = None
        try:
            loader = yaml.SafeLoader(self.text)
            return loader.get_single_node()
        except RecursionError:
            mark = loader.get_mark() if loader is not None else None
            where = self.where_text(mark) if mark is not None else self.source
            raise GestureFileError(
                f"{where}: expected a gesture file, got a document nested too deeply to be read"
            ) from None
        except yaml.MarkedYAMLError as error:
            mark = error.problem_mark or error.context_mark
            problem = error.problem or error.context or "invalid YAML"
            if error.problem and error.context:
                context, at = error.context, ""
                if error.context_mark is not None:
                    at = f"line {error.context_mark.line + 1}, column {error.context_mark.column + 1}"
                if problem.startswith("but "):  # "expected a single document ..., but found another document"
                    problem = f"{context} ({at}), {problem}" if at else f"{context}, {problem}"
                else:
                    problem = f"{problem} ({context} at {at})" if at else f"{problem} ({context})"
            where = self.where_text(mark) if mark is not None else self.source
            raise GestureFileError(f"{where}: YAML syntax error: {problem}") from None
        except yaml.reader.ReaderError as error:
            position = error.position if isinstance(error.position, int) else 0
            before = self.text[:position]
            line = before.count("\n") + 1
            column = position - (before.rfind("\n") + 1) + 1
            character = error.character
            if isinstance(character, str) and len(character) == 1:
                character = ord(character)
            shown = f"#x{character:04x}" if isinstance(character, int) else repr(character)
            raise GestureFileError(
                f"{self.source}, line {line}, column {column}: YAML syntax error: "
                f"expected printable characters, got the character {shown} ({error.reason})"
            ) from None
        except yaml.YAMLError as error:
            raise GestureFileError(f"{self.source}: YAML syntax error: {error}") from None
        finally:
            if loader is not None:
                loader.dispose()

    def count(self, node, where: str):
        """Count a node against :data:`MAX_VALUES`, which bounds the work an alias-laden document can ask for."""
        self.visited += 1
        if self.visited > MAX_VALUES:
            self.fail(node, where, f"a gesture file of at most {MAX_VALUES} values (counting each use of an alias)",
                      "more")

    def visit(self, node, where: str):
        """Count a node and refuse the tags of anything but plain values."""
        self.count(node, where)
        if node.tag not in _ALLOWED_TAGS:
            tag = node.tag.replace(_TAG, "!!", 1) if node.tag.startswith(_TAG) else node.tag
            self.fail(node, where, "plain YAML values (strings, numbers, lists, mappings; no tags such as "
                      "!!python/object)", f"a value tagged {_short(tag)}")

    def mapping(self, node, where: str, expected: str, keys, what: str) -> dict:
        """Key name -> (key node, value node) of a mapping node, merge keys (``<<``) applied."""
        self.visit(node, where)
        if not isinstance(node, MappingNode):
            self.fail(node, where, expected, self.describe(node))
        items: dict = {}
        for key, value in self.pairs(node, where, 0):
            self.visit(key, where)
            if not isinstance(key, ScalarNode) or key.tag != _STR:
                self.fail(key, where, f"{what} ({', '.join(keys)})", self.describe(key))
            if key.value not in keys:
                self.fail(key, where, f"{what} ({', '.join(keys)})",
                          f"the unknown key {_short(key.value)!r}{_suggest(key.value, keys)}")
            items[key.value] = (key, value)
        return items

    def pairs(self, node, where: str, depth: int) -> list:
        """The (key, value) node pairs of a mapping: merged ones first (earlier merges win), then its own."""
        merged: dict = {}
        own: dict = {}
        for key, value in node.value:
            self.count(key, where)
            if key.tag == _MERGE:
                if depth >= _MAX_MERGE_DEPTH:
                    self.fail(key, where, f"merge keys (<<) nested at most {_MAX_MERGE_DEPTH} deep", "more")
                self.visit(value, where)
                sources = value.value if isinstance(value, SequenceNode) else [value]
                for source in reversed(sources):
                    self.visit(source, where)
                    if not isinstance(source, MappingNode):
                        self.fail(source, where, "a mapping or a list of mappings after a merge key (<<)",
                                  self.describe(source))
                    for k, v in self.pairs(source, where, depth + 1):
                        merged[self.key_id(k)] = (k, v)
                continue
            ident = self.key_id(key)
            if ident in own:
                first = own[ident][0].start_mark
                self.fail(key, where, "each key once", f"{self.describe(key)} again "
                          f"(first given at line {first.line + 1}, column {first.column + 1})")
            own[ident] = (key, value)
        merged.update(own)
        return list(merged.values())

    @staticmethod
    def key_id(key):
        return (key.tag, key.value) if isinstance(key, ScalarNode) else ("node", id(key))

    def sequence(self, node, where: str, expected: str, nonempty: bool = True) -> list:
        self.visit(node, where)
        if not isinstance(node, SequenceNode) or (nonempty and not node.value):
            self.fail(node, where, expected, self.describe(node))
        return node.value

    def string(self, node, where: str, expected: str) -> str:
        self.visit(node, where)
        if not isinstance(node, ScalarNode) or node.tag != _STR:
            self.fail(node, where, expected, self.describe(node))
        return node.value

    def label(self, node, where: str) -> str:
        """A free name: a string, or the text of a plain number or date as written."""
        self.visit(node, where)
        if isinstance(node, ScalarNode) and node.tag in (_STR, _INT, _FLOAT, _TIMESTAMP):
            return node.value
        self.fail(node, where, "a name (a string)", self.describe(node))

    def number(self, node, where: str, expected: str, low: float | None = None, strict: bool = False,
               high: float | None = None) -> float:
        """A finite number within bounds; booleans, strings and null are refused."""
        self.visit(node, where)
        value = None
        if isinstance(node, ScalarNode):
            text = node.value.strip()
            if node.tag in (_INT, _FLOAT) and (not _NUMBER.match(text) or _LEADING_ZERO.match(text)) \
                    and text.lower().lstrip("+-") not in (".inf", ".nan"):
                # YAML 1.1 reads 010 as 8, 1:30 as 90 and 1_0 as 10: a likely typo, refused
                self.fail(node, where, f"{expected}, written as a plain decimal number", self.describe(node))
            try:
                if node.tag == _INT:
                    value = float(self.constructor.construct_yaml_int(node))
                elif node.tag == _FLOAT:
                    value = float(self.constructor.construct_yaml_float(node))
                elif node.tag == _STR and node.style is None and _NUMBER.match(node.value) \
                        and not _LEADING_ZERO.match(node.value):
                    value = float(node.value)
            except OverflowError:
                value = math.inf
            except (ValueError, TypeError):
                self.fail(node, where, expected, f"{self.describe(node)}, which cannot be read as a number")
        if value is None:
            self.fail(node, where, expected, self.describe(node))
        if not math.isfinite(value):
            self.fail(node, where, expected, f"{self.describe(node)}, which is not a finite number")
        if low is not None and (value < low or (strict and value == low)):
            self.fail(node, where, expected, self.describe(node))
        if high is not None and value > high:
            self.fail(node, where, expected, self.describe(node))
        return value

    def vector(self, node, where: str, expected: str, n: int, unit: str, bound: float = MAX_COORDINATE) -> np.ndarray:
        """``n`` finite numbers, each within ``[-bound, bound]``."""
        self.visit(node, where)
        if not isinstance(node, SequenceNode) or len(node.value) != n:
            self.fail(node, where, expected, self.describe(node))
        return np.array([self.number(item, f"{where}[{k}]", f"a number ({unit}) between -{bound:g} and {bound:g}",
                                     low=-bound, high=bound)
                         for k, item in enumerate(node.value)])

    def required(self, items: dict, key: str, node, where: str, expected: str):
        if key not in items:
            present = ", ".join(items)
            got = f"a mapping with only {present}" if present else "an empty mapping"
            self.fail(node, where, f"a {key!r} key ({expected})", got)
        return items[key][1]

    # ------------------------------------------------------------ the format
    def program(self, default_name: str) -> tuple[MotorProgram, list[str]]:
        root = self.compose()
        if root is None:
            raise GestureFileError(
                f"{self.source}, line 1, column 1: top level: expected a mapping with a 'gestures' list, "
                f"got an empty document"
            )
        where = "top level"
        items = self.mapping(root, where, "a mapping with a 'gestures' list", _PROGRAM_KEYS,
                             "a key of a gesture file")
        name = self.label(items["name"][1], "name") if "name" in items else default_name
        expected = "a non-empty list of gestures"
        node = self.required(items, "gestures", root, where, expected)
        gestures = [self.gesture(g, i) for i, g in enumerate(self.sequence(node, "gestures", expected))]
        return MotorProgram(tuple(gestures), name=name), self.warnings

    def gesture(self, node, i: int) -> Gesture:
        where = f"gestures[{i}]"
        items = self.mapping(node, where, "a gesture (a mapping with a 'targets' list)", _GESTURE_KEYS,
                             "a key of a gesture")
        name = self.label(items["name"][1], f"{where}.name") if "name" in items else f"gesture {i + 1}"
        expressivity = self.expressivity(items["expressivity"][1], f"{where}.expressivity") \
            if "expressivity" in items else Expressivity()
        hold = _GESTURE_DEFAULTS["hold"]
        if "hold" in items:
            hold = self.number(items["hold"][1], f"{where}.hold", f"a duration in seconds, 0 to {MAX_SECONDS:g}",
                               low=0.0, high=MAX_SECONDS)
        timeout = _GESTURE_DEFAULTS["timeout"]
        if "timeout" in items:
            timeout = self.number(items["timeout"][1], f"{where}.timeout",
                                  f"a duration in seconds > 0 and at most {MAX_SECONDS:g}", low=0.0, strict=True,
                                  high=MAX_SECONDS)
        targets_node = self.required(items, "targets", node, where, "a non-empty list of targets")
        targets = []
        syncs: dict = {}
        paths: list = []
        for j, t in enumerate(self.sequence(targets_node, f"{where}.targets", "a non-empty list of targets")):
            targets.extend(self.target(t, i, j, syncs, paths))
        # The gesture goes on at the latest `timeout` after its last hand-over, tracking or not.
        deadline = max(t.at for t in targets) + timeout
        for target, path_node, path_where in paths:
            end = target.at + target.path_end
            if end > deadline + 1e-9:
                self.warn(path_node, path_where,
                          f"the path ends {end:g} s after the gesture's start, but the gesture goes on at the latest "
                          f"{deadline:g} s after its start (timeout {timeout:g} s after the last target is handed "
                          f"over), so the {target.side} hand may stop tracking it early")
        try:
            return Gesture(name, tuple(targets), expressivity, hold, timeout)
        except InvalidInputError as error:
            self.fail(node, where, "a valid gesture", None, str(error))

    def expressivity(self, node, where: str) -> Expressivity:
        self.visit(node, where)
        if isinstance(node, ScalarNode) and node.tag == _STR:
            if node.value not in EXPRESSIVITY_PRESETS:
                self.fail(node, where, _EXPRESSIVITY_EXPECTED,
                          f"{self.describe(node)}{_suggest(node.value, EXPRESSIVITY_PRESETS)}")
            return EXPRESSIVITY_PRESETS[node.value]
        if not isinstance(node, MappingNode):
            self.fail(node, where, _EXPRESSIVITY_EXPECTED, self.describe(node))
        items = self.mapping(node, where, _EXPRESSIVITY_EXPECTED, _EXPRESSIVITY_KEYS, "a key of an expressivity")
        values = dict(_EXPRESSIVITY_DEFAULTS)
        if "speed" in items:
            values["speed"] = self.number(items["speed"][1], f"{where}.speed",
                                          "a speed > 0 (1 is neutral, 2 twice as fast)", low=0.0, strict=True)
        for key in ("tension", "fluidity"):
            if key in items:
                values[key] = self.number(items[key][1], f"{where}.{key}", "a number between 0 and 1",
                                          low=0.0, high=1.0)
        try:
            return Expressivity(**values)
        except InvalidInputError as error:
            self.fail(node, where, _EXPRESSIVITY_EXPECTED, None, str(error))

    def target(self, node, i: int, j: int, syncs: dict, paths: list) -> list[HandTarget]:
        where = f"gestures[{i}].targets[{j}]"
        items = self.mapping(node, where, "a target (a mapping with a 'hand' key)", _TARGET_KEYS, "a key of a target")
        hand_node = self.required(items, "hand", node, where, "right, left or both")
        hand = self.string(hand_node, f"{where}.hand", "right, left or both")
        if hand not in _HANDS:
            self.fail(hand_node, f"{where}.hand", "right, left or both",
                      f"{self.describe(hand_node)}{_suggest(hand, _HANDS)}")
        at = 0.0
        if "at" in items:
            at = self.number(items["at"][1], f"{where}.at",
                             f"a time in seconds from the start of the gesture, 0 to {MAX_SECONDS:g}",
                             low=0.0, high=MAX_SECONDS)
        given = [k for k in ("place", "position", "path") if k in items]
        if len(given) > 1:
            first = items[given[0]][0].start_mark
            self.fail(items[given[1]][0], where, "only one of place, position, path",
                      f"both {given[0]} (line {first.line + 1}, column {first.column + 1}) and {given[1]}")
        if not any(k in items for k in ("place", "position", "path", "palm", "shape")):
            present = ", ".join(items)
            self.fail(node, where, "at least one of place, position, path, palm, shape", f"only {present}")

        wrist = self.wrist_point(items, where)
        if wrist is None and "path" in items:
            wrist = self.path(items["path"][1], f"{where}.path")
        palm = self.palm(items["palm"][1], f"{where}.palm") if "palm" in items else None
        shape_node = items["shape"][1] if "shape" in items else None
        shape = shape_label = shape_nodes = None
        if shape_node is not None:
            shape, shape_label, shape_nodes = self.shape(shape_node, f"{where}.shape")
        sync = self.label(items["sync"][1], f"{where}.sync") if "sync" in items else None

        sides = ("right", "left") if hand == "both" else (hand,)
        if hand == "both" and sync is None:
            sync = f"both-{i}-{j}"
        out = []
        for side in sides:
            mirror = hand == "both" and side == "left"
            parts = []
            position = path = None
            if wrist is not None:
                position, path, text = self.wrist(wrist, side, mirror, where)
                parts.append(text)
            palm_vector = None
            if palm is not None:
                palm_vector, text = self.palm_for(palm, side, mirror)
                parts.append(text)
            if shape is not None:
                self.check_shape(shape, shape_node, shape_nodes, f"{where}.shape", side)
                parts.append(shape_label)
            try:
                own_shape = None if shape is None else {finger: angles.copy() for finger, angles in shape.items()}
                target = HandTarget(side, at, position, path, palm_vector, own_shape, ", ".join(parts), sync)
            except InvalidInputError as error:
                self.fail(node, where, "a valid target", None, str(error))
            if sync is not None:
                self.check_sync(target, items["sync"][1] if "sync" in items else node, where, syncs)
            if path is not None:
                paths.append((target, items["path"][1], f"{where}.path"))
            out.append(target)
        return out

    # ------------------------------------------------------------ parts of a target
    def place(self, node, where: str) -> _Wrist:
        text = self.string(node, where, _PLACE_EXPECTED)
        try:
            parse_place(text)
        except InvalidInputError as error:
            self.fail(node, where, _PLACE_EXPECTED, self.describe(node), str(error))
        return _Wrist("place", node, " ".join(text.split()))

    def wrist_point(self, items, where):
        """The wrist of a ``place`` or a ``position`` key of ``items``, or None when neither is there."""
        if "place" in items:
            return self.place(items["place"][1], f"{where}.place")
        if "position" in items:
            value = self.vector(items["position"][1], f"{where}.position",
                                "a wrist position [x, y, z] in metres", 3, "metres")
            return _Wrist("position", items["position"][1], value)
        return None

    def path(self, node, where: str) -> _Wrist:
        expected = "a non-empty list of points {t: seconds, place: ...} or {t: seconds, position: [x, y, z]}"
        points = []
        previous = None
        for k, point in enumerate(self.sequence(node, where, expected)):
            here = f"{where}[{k}]"
            items = self.mapping(point, here, "a path point {t: seconds, place or position: ...}", _POINT_KEYS,
                                 "a key of a path point")
            t_node = self.required(items, "t", point, here, "its time in seconds from the target's start")
            t = self.number(t_node, f"{here}.t", f"a time in seconds, 0 to {MAX_SECONDS:g}", low=0.0, high=MAX_SECONDS)
            if k == 0 and t != 0:
                self.fail(t_node, f"{here}.t", "0 (a path starts at t: 0)", self.describe(t_node))
            if previous is not None and t <= previous:
                self.fail(t_node, f"{here}.t", f"a time greater than the previous point's ({previous:g} s)",
                          self.describe(t_node))
            previous = t
            if "place" in items and "position" in items:
                self.fail(items["position"][0], here, "only one of place, position", "both")
            wrist = self.wrist_point(items, here)
            if wrist is None:
                self.fail(point, here, "a 'place' or a 'position' key", f"a mapping with only {', '.join(items)}")
            points.append((t, wrist, point))
        return _Wrist("path", node, points)

    def wrist(self, wrist: _Wrist, side: str, mirror: bool, where: str):
        """(position, path, label) of a wrist target for one side, with out-of-reach warnings."""
        if wrist.kind == "path":
            rows, texts = [], []
            for k, (t, point, point_node) in enumerate(wrist.value):
                position, point_text = self.point(point, side, mirror, point_node, f"{where}.path[{k}]")
                rows.append((t, *position))
                texts.append(point_text)
            first, last = texts[0], texts[-1]
            n = len(rows)
            text = f"path from {first}" if n == 1 else f"path of {n} points, {first} to {last}"
            return None, np.array(rows, dtype=float), text
        position, text = self.point(wrist, side, mirror, wrist.node, f"{where}.{wrist.kind}")
        return position, None, text

    def point(self, wrist: _Wrist, side: str, mirror: bool, node, where: str):
        if wrist.kind == "place":
            position = place_position(self.character, wrist.value, mirror=mirror)
            text = _mirror_place(wrist.value) if mirror else wrist.value
        else:
            position = wrist.value.copy()
            if mirror:
                position[0] = -position[0]
            text = f"position {_fmt(position)}"
        self.check_reach(position, side, mirror, node, where)
        return position, text

    def check_reach(self, position, side: str, mirror: bool, node, where: str):
        shoulder = self.character.arm(side).base[:3, 3]
        reach = self.character.arm_reach(side)
        distance = math.hypot(*(float(p) - float(s) for p, s in zip(position, shoulder)))
        if distance > reach + 1e-9:
            copy = " (its mirror for the left hand)" if mirror else ""
            self.warn(node, where,
                      f"out of reach{copy}: the {side} wrist target {_fmt(position)} m is {distance:.3g} m from the "
                      f"{side} shoulder, farther than the arm's length of {reach:.3g} m; the hand will stop short")

    def palm(self, node, where: str):
        """A palm name, or a unit vector (array) for a list."""
        self.visit(node, where)
        if isinstance(node, ScalarNode) and node.tag == _STR:
            if node.value not in PALM_ORIENTATIONS:
                self.fail(node, where, _PALM_EXPECTED,
                          f"{self.describe(node)}{_suggest(node.value, PALM_ORIENTATIONS)}")
            return node.value
        if not isinstance(node, SequenceNode):
            self.fail(node, where, _PALM_EXPECTED, self.describe(node))
        vector = self.vector(node, where, _PALM_EXPECTED, 3, "a component of the palm vector")
        if math.hypot(*vector) < 1e-9:
            self.fail(node, where, _PALM_EXPECTED, "a zero vector")
        try:
            return palm_direction(vector)
        except InvalidInputError as error:
            self.fail(node, where, _PALM_EXPECTED, None, str(error))

    @staticmethod
    def palm_for(palm, side: str, mirror: bool):
        if isinstance(palm, str):
            return palm_direction(palm, side), f"palm {palm}"
        vector = palm.copy()
        if mirror:
            vector[0] = -vector[0]
        return vector, f"palm {_fmt(vector)}"

    def shape(self, node, where: str):
        """(finger -> angles [rad], label, finger -> angle nodes) of a shape name or a mapping in degrees."""
        self.visit(node, where)
        if isinstance(node, ScalarNode) and node.tag == _STR:
            if node.value not in HAND_SHAPES:
                self.fail(node, where, _SHAPE_EXPECTED, f"{self.describe(node)}{_suggest(node.value, HAND_SHAPES)}")
            return hand_shape(node.value), node.value, {}
        if not isinstance(node, MappingNode) or not node.value:
            self.fail(node, where, _SHAPE_EXPECTED, self.describe(node))
        items = self.mapping(node, where, _SHAPE_EXPECTED, FINGER_NAMES, "a finger")
        degrees, nodes = {}, {}
        for finger, (_, value) in items.items():
            angles = self.vector(value, f"{where}.{finger}", f"4 joint angles in degrees for the {finger}", 4,
                                 "degrees", bound=360.0)
            degrees[finger] = tuple(angles)
            nodes[finger] = value.value
        try:
            return hand_shape(degrees), "custom shape (" + ", ".join(degrees) + ")", nodes
        except InvalidInputError as error:
            self.fail(node, where, _SHAPE_EXPECTED, None, str(error))

    def check_shape(self, shape: dict, node, nodes: dict, where: str, side: str):
        """Warn about finger angles outside the joint ranges of the character."""
        for finger, angles in shape.items():
            chain = self.character.chains[f"{side}_{finger}"]
            joints = THUMB_JOINT_NAMES if finger == "thumb" else FINGER_JOINT_NAMES
            for k, angle in enumerate(angles):
                low, high = chain.lower[k], chain.upper[k]
                if angle < low - 1e-9 or angle > high + 1e-9:
                    located = (nodes[finger][k], f"{where}.{finger}[{k}]") if finger in nodes else (node, where)
                    self.warn(*located,
                              f"{joints[k]} = {math.degrees(angle):.4g} deg is outside the {side} {finger}'s "
                              f"range [{math.degrees(low):.4g}, {math.degrees(high):.4g}] deg; "
                              f"the target will be clipped to the range")

    def check_sync(self, target: HandTarget, node, where: str, syncs: dict):
        """Warn when targets sharing a sync label are not handed over at the same time."""
        first = syncs.setdefault(target.sync, target)
        if first is not target and first.at != target.at:
            self.warn(node, where,
                      f"sync {target.sync!r} is shared by targets handed over at {first.at:g} s and {target.at:g} s; "
                      f"only targets handed over at the same time arrive together")
