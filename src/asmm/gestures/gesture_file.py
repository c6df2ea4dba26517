"""Gesture files: motor programs written as YAML (or JSON) documents.

A gesture file describes a :class:`~asmm.gestures.program.MotorProgram`: a
list of gestures played one after the other, each made of timed targets for
the right hand, the left hand or both.  The format is documented in
``docs/gestures.md``; in short::

    name: figure 11
    gestures:
      - name: right hand to the chest, palm inward, V
        expressivity: calm
        targets:
          - {hand: right, place: chest right near, palm: inward, shape: V}

Reading never executes anything: the text is composed into a YAML node tree
with :class:`yaml.SafeLoader` and checked node by node
(:mod:`asmm.gestures.yaml_nodes`); only plain values (strings, numbers,
booleans, null, lists and mappings) are accepted.  This module reads the
format: the keys, the kinds of values and the names; the bounds of times,
durations and expressivity are those the gesture model
(:mod:`asmm.gestures.program`) checks, and its errors are located in the file.
Every problem raises :class:`~asmm.errors.GestureFileError` whose message
gives the file, the line and column, the place in the document (e.g.
``gestures[0].targets[1].shape``), what was expected and what was found.
Things that are legal but probably not meant, such as a target out of the
arm's reach, are returned as warnings in the same format
(:mod:`asmm.gestures.gesture_lints`).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
from yaml.nodes import MappingNode, SequenceNode

from ..character.arm import SIDES
from ..character.body import Character
from ..character.hand import FINGER_NAMES
from ..control.trajectory import power_law_path
from ..errors import GestureFileError, InvalidInputError
from .gesture_lints import warn_out_of_reach, warn_path_beyond_timeout, warn_shape_out_of_range, warn_sync_apart
from .program import EXPRESSIVITY_PRESETS, Expressivity, Gesture, HandTarget, MotorProgram
from .targets import HAND_SHAPES, PALM_ORIENTATIONS, format_vector, hand_shape, palm_direction, place_position
from .yaml_nodes import NodeReader, short_text, suggestion

__all__ = ["load_gesture_file", "parse_gesture_text"]

#: Largest gesture file read [bytes]; for text, the largest number of characters.
MAX_FILE_SIZE = 2_000_000
#: Most value checks reading a document may take (each use of an alias counts again): a bound on the work.
MAX_VALUES = 500_000
#: Largest coordinate of a position [m] or palm vector accepted in a file (beyond, a typo, not a place in the room).
MAX_COORDINATE = 100.0
#: Largest finger angle [deg], either way, accepted in a file.
MAX_DEGREES = 360.0

_PROGRAM_KEYS = ("name", "gestures")
_GESTURE_KEYS = ("name", "expressivity", "hold", "timeout", "targets")
_TARGET_KEYS = ("hand", "at", "place", "position", "path", "palm", "shape", "sync", "rest", "expressivity")
_POINT_KEYS = ("t", "place", "position")
_EXPRESSIVITY_KEYS = ("speed", "tension", "fluidity")
_HANDS = (*SIDES, "both")
#: What a number of the file is, for messages; its bounds are checked, and said, by the gesture model (program.py).
_AT = "a time in seconds from the start of the gesture"
_DURATION = "a duration in seconds"
_TIME = "a time in seconds"
_EXPRESSIVITY_NUMBERS = {"speed": "a speed", "tension": "a number", "fluidity": "a number"}
#: An InvalidInputError of the gesture model: "<parameter> must be <expected>, got <found>".
_MODEL_ERROR = re.compile(r"(?P<name>.+?) must be (?P<expected>.+), got .*\Z", re.S)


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
        If ``character`` is not a :class:`~asmm.character.body.Character`.
    """
    try:
        source = os.fspath(path)
    except TypeError:
        raise GestureFileError(f"expected the path of a gesture file, got {short_text(repr(path))}") from None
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
        If ``character`` is not a :class:`~asmm.character.body.Character`.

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
        raise InvalidInputError(f"character must be a Character, got {short_text(repr(character))}")
    source = str(source)
    try:
        text = _as_text(text, source)
        return _GestureReader(text, source, character).program(_default_name)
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


class _GestureReader(NodeReader):
    """Reads a composed document into a motor program: the gesture format, on the checks of :class:`NodeReader`."""

    def __init__(self, text: str, source: str, character: Character):
        super().__init__(text, source, MAX_VALUES)
        self.character = character

    def build(self, make, node, where: str, expected: str, fields: dict):
        """``make()``, with an :class:`InvalidInputError` of the gesture model turned into a located error.

        The model's messages name the parameter at fault (``"hold must be >=
        0, got -0.5"``); ``fields`` maps such names to ``(node, place, what)``:
        the error is located at that node, and says ``expected <what> <what
        the model expects>, got <the value as written>``.  Any other error is
        located at ``node`` with ``expected``.
        """
        try:
            return make()
        except InvalidInputError as error:
            said = _MODEL_ERROR.match(str(error))
            if said and said["name"] in fields:
                value_node, place, what = fields[said["name"]]
                self.fail(value_node, place, f"{what} {said['expected']}".strip(), self.written(value_node))
            self.fail(node, where, expected, None, str(error))

    # ------------------------------------------------------------ the document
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
        times, fields = {}, {}
        for key in ("hold", "timeout"):
            if key in items:
                fields[key] = (items[key][1], f"{where}.{key}", _DURATION)
                times[key] = self.number(items[key][1], f"{where}.{key}", _DURATION)
        targets_node = self.required(items, "targets", node, where, "a non-empty list of targets")
        targets = []
        syncs: dict = {}
        paths: list = []
        for j, t in enumerate(self.sequence(targets_node, f"{where}.targets", "a non-empty list of targets")):
            targets.extend(self.target(t, i, j, syncs, paths))
        gesture = self.build(lambda: Gesture(name, tuple(targets), expressivity, **times), node, where,
                             "a valid gesture", fields)
        warn_path_beyond_timeout(self, gesture, paths)
        return gesture

    def expressivity(self, node, where: str) -> Expressivity:
        self.visit(node, where)
        if self.is_string(node):
            if node.value not in EXPRESSIVITY_PRESETS:
                self.fail(node, where, _EXPRESSIVITY_EXPECTED,
                          f"{self.describe(node)}{suggestion(node.value, EXPRESSIVITY_PRESETS)}")
            return EXPRESSIVITY_PRESETS[node.value]
        items = self.mapping(node, where, _EXPRESSIVITY_EXPECTED, _EXPRESSIVITY_KEYS, "a key of an expressivity")
        fields = {key: (value, f"{where}.{key}", _EXPRESSIVITY_NUMBERS[key]) for key, (_, value) in items.items()}
        values = {key: self.number(value, place, what) for key, (value, place, what) in fields.items()}
        return self.build(lambda: Expressivity(**values), node, where, _EXPRESSIVITY_EXPECTED, fields)

    def target(self, node, i: int, j: int, syncs: dict, paths: list) -> list[HandTarget]:
        """The target as written (``hand: both``: for the right hand), then its mirror image for ``both``."""
        where = f"gestures[{i}].targets[{j}]"
        items = self.mapping(node, where, "a target (a mapping with a 'hand' key)", _TARGET_KEYS, "a key of a target")
        hand_node = self.required(items, "hand", node, where, "right, left or both")
        hand = self.string(hand_node, f"{where}.hand", "right, left or both")
        if hand not in _HANDS:
            self.fail(hand_node, f"{where}.hand", "right, left or both",
                      f"{self.describe(hand_node)}{suggestion(hand, _HANDS)}")
        fields = {}
        at = 0.0
        if "at" in items:
            fields["at"] = (items["at"][1], f"{where}.at", _AT)
            at = self.number(items["at"][1], f"{where}.at", _AT)
        given = [k for k in ("place", "position", "path") if k in items]
        if len(given) > 1:
            first = items[given[0]][0].start_mark
            self.fail(items[given[1]][0], where, "only one of place, position, path",
                      f"both {given[0]} (line {first.line + 1}, column {first.column + 1}) and {given[1]}")
        rest = "rest" in items and self.boolean(items["rest"][1], f"{where}.rest", "true or false")
        if rest:
            wrist = [k for k in ("place", "position", "path", "palm") if k in items]
            if wrist:
                self.fail(items[wrist[0]][0], where, "no place, position, path or palm with rest: true",
                          f"{wrist[0]} (rest is the arm's own posture)")
        elif not any(k in items for k in ("place", "position", "path", "palm", "shape")):
            present = ", ".join(items)
            self.fail(node, where, "at least one of place, position, path, palm, shape, or rest: true", f"only {present}")

        side = "right" if hand == "both" else hand
        parts = []
        position = path = None
        points = []  # (node, place) of each wrist point, for the reach warnings
        if "path" in items:
            path, text, points = self.path(items["path"][1], f"{where}.path", fields)
            parts.append(text)
        elif given:
            position, text, point = self.wrist_point(items, where)
            parts.append(text)
            points.append(point)
        palm = None
        if "palm" in items:
            palm, text = self.palm(items["palm"][1], f"{where}.palm", side)
            parts.append(text)
        shape = shape_nodes = None
        if rest:
            parts.append("rest")
        if "shape" in items:
            shape, text, shape_nodes = self.shape(items["shape"][1], f"{where}.shape")
            parts.append(text)
        sync = self.label(items["sync"][1], f"{where}.sync") if "sync" in items else None
        if hand == "both" and sync is None:
            sync = f"both-{i}-{j}"
        expressivity = self.expressivity(items["expressivity"][1], f"{where}.expressivity") \
            if "expressivity" in items else None

        target = self.build(lambda: HandTarget(side, at, position, path, palm, shape, ", ".join(parts), sync, rest,
                                               expressivity), node, where, "a valid target", fields)
        out = [target] if hand != "both" else [target, target.mirrored()]
        for k, one in enumerate(out):
            if points:
                warn_out_of_reach(self, self.character, one, points, mirrored=k == 1)
            if shape is not None:
                warn_shape_out_of_range(self, self.character, one, items["shape"][1], shape_nodes, f"{where}.shape")
            if sync is not None:
                warn_sync_apart(self, one, items["sync"][1] if "sync" in items else node, where, syncs)
            if path is not None:
                paths.append((one, items["path"][1], f"{where}.path"))
        return out

    # ------------------------------------------------------------ parts of a target
    def wrist_point(self, items, where: str):
        """(position, label text, (node, place)) of the ``place`` or ``position`` key of ``items``, or None."""
        if "place" in items:
            node, here = items["place"][1], f"{where}.place"
            text = self.string(node, here, _PLACE_EXPECTED)
            try:
                position = place_position(self.character, text)
            except InvalidInputError as error:
                self.fail(node, here, _PLACE_EXPECTED, self.describe(node), str(error))
            return position, " ".join(text.split()), (node, here)
        if "position" in items:
            node, here = items["position"][1], f"{where}.position"
            position = np.array(self.vector(node, here, "a wrist position [x, y, z] in metres", 3, "metres",
                                            MAX_COORDINATE))
            return position, f"position {format_vector(position)}", (node, here)
        return None

    def path(self, node, where: str, fields: dict):
        """(rows (t, x, y, z), label text, (node, place) of each point) of a path; its times go into ``fields``.

        Points without a time are via-points, timed by the two-thirds power law
        (:func:`~asmm.control.trajectory.power_law_path`); every point has a time, or none has.
        """
        expected = "a non-empty list of points {t: seconds, place: ...} or {t: seconds, position: [x, y, z]}"
        rows, texts, points = [], [], []
        timed = None
        for k, point in enumerate(self.sequence(node, where, expected)):
            here = f"{where}[{k}]"
            items = self.mapping(point, here, "a path point {t: seconds, place or position: ...}", _POINT_KEYS,
                                 "a key of a path point")
            if timed is None:
                timed = "t" in items
            if timed:
                t_node = self.required(items, "t", point, here, "its time in seconds from the target's start, as the first point has")
                fields[f"path[{k}, 0]"] = (t_node, f"{here}.t", _TIME)
                t = self.number(t_node, f"{here}.t", _TIME)
            elif "t" in items:
                self.fail(items["t"][0], here, "no time, as the first point has none (via-points timed by the "
                          "two-thirds power law)", "a time")
            else:
                t = 0.0
            if "place" in items and "position" in items:
                self.fail(items["position"][0], here, "only one of place, position", "both")
            wrist = self.wrist_point(items, here)
            if wrist is None:
                self.fail(point, here, "a 'place' or a 'position' key", f"a mapping with only {', '.join(items)}")
            rows.append((t, *wrist[0]))
            texts.append(wrist[1])
            points.append((point, here))
        n = len(rows)
        if not timed:
            if len({tuple(r[1:]) for r in rows}) < 2:
                self.fail(node, where, "at least two different via-points (a path without times)", f"{n} point(s)")
            rows = power_law_path(np.array(rows, dtype=float)[:, 1:])
            text = f"path through {n} points, {texts[0]} to {texts[-1]}"
            return rows, text, points
        text = f"path from {texts[0]}" if n == 1 else f"path of {n} points, {texts[0]} to {texts[-1]}"
        return np.array(rows, dtype=float), text, points

    def palm(self, node, where: str, side: str):
        """(unit palm normal for ``side``, label text) of a palm name or vector."""
        self.visit(node, where)
        if self.is_string(node):
            if node.value not in PALM_ORIENTATIONS:
                self.fail(node, where, _PALM_EXPECTED,
                          f"{self.describe(node)}{suggestion(node.value, PALM_ORIENTATIONS)}")
            return palm_direction(node.value, side), f"palm {node.value}"
        if not isinstance(node, SequenceNode):
            self.fail(node, where, _PALM_EXPECTED, self.describe(node))
        vector = self.vector(node, where, _PALM_EXPECTED, 3, "a component of the palm vector", MAX_COORDINATE)
        unit = self.build(lambda: palm_direction(vector), node, where, _PALM_EXPECTED, {"palm": (node, where, "")})
        return unit, f"palm {format_vector(unit)}"

    def shape(self, node, where: str):
        """(finger -> angles [rad], label text, finger -> angle nodes) of a shape name or a mapping in degrees."""
        self.visit(node, where)
        if self.is_string(node):
            if node.value not in HAND_SHAPES:
                self.fail(node, where, _SHAPE_EXPECTED,
                          f"{self.describe(node)}{suggestion(node.value, HAND_SHAPES)}")
            return hand_shape(node.value), node.value, {}
        if not isinstance(node, MappingNode) or not node.value:
            self.fail(node, where, _SHAPE_EXPECTED, self.describe(node))
        items = self.mapping(node, where, _SHAPE_EXPECTED, FINGER_NAMES, "a finger")
        degrees, nodes = {}, {}
        for finger, (_, value) in items.items():
            degrees[finger] = self.vector(value, f"{where}.{finger}", f"4 joint angles in degrees for the {finger}", 4,
                                          "degrees", MAX_DEGREES)
            nodes[finger] = value.value
        try:
            return hand_shape(degrees), "custom shape (" + ", ".join(degrees) + ")", nodes
        except InvalidInputError as error:
            self.fail(node, where, _SHAPE_EXPECTED, None, str(error))
