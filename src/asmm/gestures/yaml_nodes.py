"""Reading a YAML document safely, node by node, with located errors.

The text is composed into a node tree with :class:`yaml.SafeLoader` (nothing
is ever constructed from it but plain values), and a :class:`NodeReader`
checks the nodes one by one: a mapping with known keys, a list, a string, a
finite number...  Every problem raises :class:`~asmm.errors.GestureFileError`
with the message ``"SOURCE, line L, column C: PLACE: expected WHAT, got
WHAT"``, the line and column (counted from 1) of the node at fault.  What the
document means is left to the caller (:mod:`asmm.gestures.gesture_file`).
"""

from __future__ import annotations

import difflib
import math
import re

import yaml
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, ScalarNode, SequenceNode

from ..errors import GestureFileError

__all__ = ["NodeReader", "short_text", "suggestion"]

#: Deepest chain of ``<<`` merge keys followed.
_MAX_MERGE_DEPTH = 32

_TAG = "tag:yaml.org,2002:"
_STR, _INT, _FLOAT, _BOOL, _NULL = (_TAG + t for t in ("str", "int", "float", "bool", "null"))
_SEQ, _MAP, _MERGE, _TIMESTAMP = (_TAG + t for t in ("seq", "map", "merge", "timestamp"))
_ALLOWED_TAGS = frozenset((_STR, _INT, _FLOAT, _BOOL, _NULL, _SEQ, _MAP, _TIMESTAMP))
_LEADING_ZERO = re.compile(r"[-+]?0[0-9]")
#: A plain decimal number; YAML 1.1 leaves some of them (``1e3``) as strings although JSON reads them as numbers.
_NUMBER = re.compile(r"[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?\Z")


def short_text(text: str, limit: int = 60) -> str:
    """``text``, cut to at most ``limit`` characters (ending in ``...``) for a message.

    Parameters
    ----------
    text : str
    limit : int

    Returns
    -------
    str
    """
    return text if len(text) <= limit else text[: limit - 3] + "..."


def suggestion(word, choices) -> str:
    """`` (did you mean 'x'?)`` for a near miss of ``word`` among ``choices``, else ``""``.

    Parameters
    ----------
    word : object
        What was found; only a string gets a suggestion.
    choices : iterable of str
        The accepted words.

    Returns
    -------
    str

    Examples
    --------
    >>> suggestion("tagets", ["name", "targets"])
    " (did you mean 'targets'?)"
    """
    if not isinstance(word, str):
        return ""
    by_lower = {c.lower(): c for c in choices}
    if word.lower() in by_lower and by_lower[word.lower()] != word:
        return f" (did you mean {by_lower[word.lower()]!r}?)"
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.75)
    return f" (did you mean {close[0]!r}?)" if close else ""


class NodeReader:
    """Composes a YAML text and checks its nodes, raising located errors.

    Parameters
    ----------
    text : str
        The document.
    source : str
        Its name in messages (a file name, ``<string>``).
    max_values : int
        Most node checks reading may take (each use of an alias counts
        again): a bound on the work an alias-laden document can ask for.

    Attributes
    ----------
    warnings : list of str
        The messages of :meth:`warn`, in order.
    """

    def __init__(self, text: str, source: str, max_values: int):
        self.text = text
        self.source = source
        self.max_values = max_values
        self.warnings: list[str] = []
        self.visited = 0
        self._constructor = SafeConstructor()

    # ------------------------------------------------------------ messages
    def where_text(self, mark) -> str:
        """``"SOURCE, line L, column C"`` of a YAML mark (counted from 1)."""
        return f"{self.source}, line {mark.line + 1}, column {mark.column + 1}"

    def fail(self, node, where: str, expected: str, got: str | None = None, detail: str | None = None):
        """Raise the located error ``"SOURCE, line L, column C: WHERE: expected EXPECTED, got GOT: DETAIL"``.

        Parameters
        ----------
        node : yaml.Node
            The node at fault; its start gives the line and column.
        where : str
            The place in the document, e.g. ``gestures[0].targets[1].shape``.
        expected : str
        got : str, optional
            What was found, usually :meth:`describe` of the node.
        detail : str, optional
            More on why, appended after a colon.

        Raises
        ------
        GestureFileError
            Always.
        """
        message = f"{self.where_text(node.start_mark)}: {where}: expected {expected}"
        if got is not None:
            message += f", got {got}"
        if detail:
            message += f": {short_text(detail, 400)}"
        raise GestureFileError(message)

    def warn(self, node, where: str, message: str) -> None:
        """Add ``"SOURCE, line L, column C: WHERE: MESSAGE"`` to :attr:`warnings`."""
        self.warnings.append(f"{self.where_text(node.start_mark)}: {where}: {message}")

    def describe(self, node) -> str:
        """What a node is, for "got ..." in messages: a scalar as written, a list by its length."""
        if isinstance(node, MappingNode):
            return "a mapping" if node.value else "an empty mapping"
        if isinstance(node, SequenceNode):
            n = len(node.value)
            return "an empty list" if n == 0 else f"a list of {n} item{'s' if n > 1 else ''}"
        if node.tag == _STR:
            return repr(short_text(node.value))
        value = short_text(node.value)
        if node.tag == _NULL:
            return "nothing (null)" if node.value in ("", "~") else "null" if value == "null" else f"{value} (null)"
        if node.tag == _BOOL:
            return f"{value} (a boolean)"
        if node.tag == _TIMESTAMP:
            return f"{value} (a date)"
        return value

    def written(self, node) -> str:
        """A node as written in the text when it fits on one short line (``[0, 0, 0]``), else :meth:`describe`."""
        if not isinstance(node, ScalarNode):
            text = self.text[node.start_mark.index:node.end_mark.index]
            if "\n" not in text and len(text) <= 60:
                return text
        return self.describe(node)

    @staticmethod
    def is_string(node) -> bool:
        """Whether a node is a plain or quoted string (not a number, a boolean, null, a list...)."""
        return isinstance(node, ScalarNode) and node.tag == _STR

    # ------------------------------------------------------------ reading nodes
    def compose(self):
        """The node tree of the document (None if it is empty), with YAML errors located."""
        if _FAST_LOADER is not None:
            fast = _FAST_LOADER(self.text)
            try:
                return fast.get_single_node()
            except yaml.YAMLError:
                pass  # read again below, by PyYAML's own composer, for its more precise message
            finally:
                fast.dispose()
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

    def count(self, node, where: str) -> None:
        """Count a node against :attr:`max_values`, which bounds the work an alias-laden document can ask for."""
        self.visited += 1
        if self.visited > self.max_values:
            self.fail(node, where, f"a gesture file of at most {self.max_values} values (counting each use of an alias)",
                      "more")

    def visit(self, node, where: str) -> None:
        """Count a node and refuse the tags of anything but plain values."""
        self.count(node, where)
        if isinstance(node, ScalarNode) and not _encodable(node.value):
            bad = next(c for c in node.value if not _encodable(c))
            self.fail(node, where, "text that can be written as UTF-8",
                      f"the lone surrogate \\u{ord(bad):04x} (an escape such as \"\\ud800\" that is half of a character)")
        if node.tag not in _ALLOWED_TAGS:
            tag = node.tag.replace(_TAG, "!!", 1) if node.tag.startswith(_TAG) else node.tag
            self.fail(node, where, "plain YAML values (strings, numbers, lists, mappings; no tags such as "
                      "!!python/object)", f"a value tagged {short_text(tag)}")

    def mapping(self, node, where: str, expected: str, keys, what: str) -> dict:
        """Key name -> (key node, value node) of a mapping node with only ``keys``, merge keys (``<<``) applied.

        ``what`` names a key in messages (``"a key of a gesture"``).
        """
        self.visit(node, where)
        if not isinstance(node, MappingNode):
            self.fail(node, where, expected, self.describe(node))
        items: dict = {}
        for key, value in self._pairs(node, where, 0):
            self.visit(key, where)
            if not self.is_string(key):
                self.fail(key, where, f"{what} ({', '.join(keys)})", self.describe(key))
            if key.value not in keys:
                self.fail(key, where, f"{what} ({', '.join(keys)})",
                          f"the unknown key {short_text(key.value)!r}{suggestion(key.value, keys)}")
            items[key.value] = (key, value)
        return items

    def _pairs(self, node, where: str, depth: int) -> list:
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
                    for k, v in self._pairs(source, where, depth + 1):
                        merged[_key_id(k)] = (k, v)
                continue
            ident = _key_id(key)
            if ident in own:
                first = own[ident][0].start_mark
                self.fail(key, where, "each key once", f"{self.describe(key)} again "
                          f"(first given at line {first.line + 1}, column {first.column + 1})")
            own[ident] = (key, value)
        merged.update(own)
        return list(merged.values())

    def sequence(self, node, where: str, expected: str, nonempty: bool = True) -> list:
        """The item nodes of a list node (refused when empty, unless ``nonempty`` is False)."""
        self.visit(node, where)
        if not isinstance(node, SequenceNode) or (nonempty and not node.value):
            self.fail(node, where, expected, self.describe(node))
        return node.value

    def string(self, node, where: str, expected: str) -> str:
        """The text of a string node."""
        self.visit(node, where)
        if not self.is_string(node):
            self.fail(node, where, expected, self.describe(node))
        return node.value

    def boolean(self, node, where: str, expected: str) -> bool:
        """The value of a ``true`` or ``false`` node (YAML 1.2 spellings only)."""
        self.visit(node, where)
        if not (isinstance(node, ScalarNode) and node.tag == _BOOL and node.value.lower() in ("true", "false")):
            self.fail(node, where, expected, self.describe(node))
        return node.value.lower() == "true"

    def label(self, node, where: str) -> str:
        """A free name: a string, or the text of a plain number or date as written."""
        self.visit(node, where)
        if isinstance(node, ScalarNode) and node.tag in (_STR, _INT, _FLOAT, _TIMESTAMP):
            return node.value
        self.fail(node, where, "a name (a string)", self.describe(node))

    def number(self, node, where: str, expected: str, low: float | None = None, high: float | None = None) -> float:
        """A finite number, written as a plain decimal, within ``[low, high]`` when given.

        Booleans, quoted strings, null and the YAML 1.1 forms with surprising
        values (``010``, ``1:30``, ``1_0``, ``0x10``) are refused.
        """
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
                    value = float(self._constructor.construct_yaml_int(node))
                elif node.tag == _FLOAT:
                    value = float(self._constructor.construct_yaml_float(node))
                elif node.tag == _STR and not node.style and _NUMBER.match(node.value) \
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
        if (low is not None and value < low) or (high is not None and value > high):
            self.fail(node, where, expected, self.describe(node))
        return value

    def vector(self, node, where: str, expected: str, n: int, unit: str, bound: float) -> list[float]:
        """``n`` finite numbers, each within ``[-bound, bound]``; ``unit`` names one in messages."""
        self.visit(node, where)
        if not isinstance(node, SequenceNode) or len(node.value) != n:
            self.fail(node, where, expected, self.describe(node))
        return [self.number(item, f"{where}[{k}]", f"a number ({unit}) between -{bound:g} and {bound:g}",
                            low=-bound, high=bound)
                for k, item in enumerate(node.value)]

    def required(self, items: dict, key: str, node, where: str, expected: str):
        """The value node of ``key`` in the ``items`` of :meth:`mapping`, refused when missing."""
        if key not in items:
            present = ", ".join(items)
            got = f"a mapping with only {present}" if present else "an empty mapping"
            self.fail(node, where, f"a {key!r} key ({expected})", got)
        return items[key][1]


#: libyaml's composer when PyYAML has it: many times faster than PyYAML's own on large files, which is used
#: only to word the message of a document libyaml refuses (a syntax error, nesting over 1,000 deep, a lone
#: surrogate escape).
_FAST_LOADER = getattr(yaml, "CSafeLoader", None)


def _encodable(text: str) -> bool:
    """Whether ``text`` can be written as UTF-8 (it holds no lone surrogate such as ``"\\ud800"``)."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def _key_id(key):
    return (key.tag, key.value) if isinstance(key, ScalarNode) else ("node", id(key))
