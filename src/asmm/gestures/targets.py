"""What a target is made of (paper figure 11): a position, a palm orientation and a hand shape.

* **Places** of the signing space in front of the body: a height (``head``,
  ``chin``, ``shoulder``, ``chest``, ``waist``: the landmarks of
  :data:`asmm.character.body.LANDMARK_FRACTIONS`), a side (``right``,
  ``centre``, ``left``: the character's own right and left) and a depth
  (``near``, ``far``).  A place is the position of the **wrist** [m].
* **Palm orientations**: the direction the palm faces, a unit vector in the
  world frame (``x`` right, ``y`` forward, ``z`` up).  ``inward`` faces the
  body's midline, ``outward`` away from it: the names are those of the right
  hand, and the left hand's are their mirror images (only ``inward`` and
  ``outward`` change).
* **Hand shapes**: joint angles of the five fingers [deg], thumb first, in the
  joint order of :mod:`asmm.character.hand`.
"""

from __future__ import annotations

import re

import numpy as np

from ..character.arm import SIDES, check_side, other_side
from ..character.body import Character
from ..character.hand import FINGER_NAMES
from ..errors import InvalidInputError
from ..kinematics.mirror import mirror_vectors

__all__ = [
    "HAND_SHAPES",
    "PALM_ORIENTATIONS",
    "PLACE_HEIGHTS",
    "PLACE_SIDES",
    "PLACE_DEPTHS",
    "place_position",
    "palm_direction",
    "hand_shape",
    "parse_place",
    "format_vector",
    "mirror_label",
]

#: Heights of the signing space, landmarks of the body.
PLACE_HEIGHTS = ("head", "chin", "shoulder", "chest", "waist")
#: Sides: x as a fraction of body height (the shoulders are at +-0.13 H).
PLACE_SIDES = {"right": 0.13, "centre": 0.0, "left": -0.13}
#: Depths: y in front of the body as a fraction of body height.
PLACE_DEPTHS = {"near": 0.16, "far": 0.26}

#: Palm normals for the right hand, world frame (the left hand's are their mirror images).
PALM_ORIENTATIONS = {
    "down": (0.0, 0.0, -1.0),
    "up": (0.0, 0.0, 1.0),
    "forward": (0.0, 1.0, 0.0),
    "back": (0.0, -1.0, 0.0),
    "inward": (-1.0, 0.0, 0.0),
    "outward": (1.0, 0.0, 0.0),
}

_FIST = (0.0, 85.0, 95.0, 60.0)
_STRAIGHT = (0.0, 0.0, 0.0, 0.0)
#: Named hand shapes: finger name -> 4 joint angles [deg].
HAND_SHAPES = {
    "relaxed": {"thumb": (20.0, 0.0, 10.0, 10.0), "index": (0.0, 20.0, 25.0, 10.0), "middle": (0.0, 22.0, 28.0, 12.0),
                "ring": (0.0, 25.0, 30.0, 12.0), "little": (0.0, 28.0, 32.0, 14.0)},
    "flat": {"thumb": (5.0, 0.0, 0.0, 0.0), "index": _STRAIGHT, "middle": _STRAIGHT, "ring": _STRAIGHT, "little": _STRAIGHT},
    "open": {"thumb": (60.0, -15.0, 0.0, 0.0), "index": (15.0, -5.0, 0.0, 0.0), "middle": (5.0, -5.0, 0.0, 0.0),
             "ring": (12.0, -5.0, 0.0, 0.0), "little": (20.0, -5.0, 0.0, 0.0)},
    "fist": {"thumb": (30.0, 15.0, 40.0, 30.0), "index": _FIST, "middle": _FIST, "ring": _FIST, "little": _FIST},
    "point": {"thumb": (25.0, 15.0, 35.0, 25.0), "index": _STRAIGHT, "middle": _FIST, "ring": _FIST, "little": _FIST},
    "V": {"thumb": (25.0, 15.0, 35.0, 25.0), "index": (12.0, 0.0, 0.0, 0.0), "middle": (-12.0, 0.0, 0.0, 0.0),
          "ring": _FIST, "little": _FIST},
    "pinch": {"thumb": (55.0, 10.0, 20.0, 20.0), "index": (0.0, 45.0, 50.0, 20.0), "middle": (0.0, 30.0, 35.0, 15.0),
              "ring": (0.0, 30.0, 35.0, 15.0), "little": (0.0, 30.0, 35.0, 15.0)},
}


def parse_place(text: str) -> tuple[str, str, str]:
    """Split a place such as ``"chest right near"`` into (height, side, depth).

    The words may come in any order; a missing side is ``centre``, a missing
    depth ``near``.

    Raises
    ------
    InvalidInputError
        On an unknown or repeated word, or a missing height.

    Examples
    --------
    >>> parse_place("far chin left")
    ('chin', 'left', 'far')
    """
    if not isinstance(text, str):
        raise InvalidInputError(f"place must be a string such as 'chest right near', got {text!r}")
    height = side = depth = None
    for word in text.split():
        if word in PLACE_HEIGHTS:
            if height is not None:
                raise InvalidInputError(f"place {text!r} has two heights")
            height = word
        elif word in PLACE_SIDES:
            if side is not None:
                raise InvalidInputError(f"place {text!r} has two sides")
            side = word
        elif word in PLACE_DEPTHS:
            if depth is not None:
                raise InvalidInputError(f"place {text!r} has two depths")
            depth = word
        else:
            raise InvalidInputError(
                f"place {text!r}: unknown word {word!r}, expected a height {PLACE_HEIGHTS}, "
                f"a side {tuple(PLACE_SIDES)} or a depth {tuple(PLACE_DEPTHS)}"
            )
    if height is None:
        raise InvalidInputError(f"place {text!r} needs a height, one of {PLACE_HEIGHTS}")
    return height, side or "centre", depth or "near"


def place_position(character: Character, text: str, mirror: bool = False) -> np.ndarray:
    """The wrist position [m] of a named place, shape (3,).

    Parameters
    ----------
    character : Character
    text : str
        A place, see :func:`parse_place`.
    mirror : bool
        Reflect the place through the midline with
        :func:`~asmm.kinematics.mirror.mirror_vectors` (where the left hand
        goes for a right-hand place, as :meth:`HandTarget.mirrored
        <asmm.gestures.program.HandTarget.mirrored>` sends it).

    Examples
    --------
    >>> place_position(Character(), "chest centre far").round(3).tolist()
    [0.0, 0.455, 1.26]
    """
    height, side, depth = parse_place(text)
    h = character.height
    position = np.array([PLACE_SIDES[side] * h, PLACE_DEPTHS[depth] * h, character.landmark(height)])
    return mirror_vectors(position) if mirror else position


def palm_direction(name, side: str = "right") -> np.ndarray:
    """Unit palm normal in the world frame, shape (3,), from a name or a vector.

    Parameters
    ----------
    name : str or array_like of shape (3,)
        A name of :data:`PALM_ORIENTATIONS`, or a non-zero vector, taken as
        given for either hand and normalised.
    side : {"right", "left"}
        The hand a name is read for: the names are those of the right hand
        and the left hand's are their mirror images, so ``inward`` (towards
        the midline) is ``-x`` for the right hand and ``+x`` for the left.

    Raises
    ------
    InvalidInputError
        On an unknown name, or a vector that is not 3 finite numbers of non-zero length.
    """
    check_side(side)
    if isinstance(name, str):
        if name not in PALM_ORIENTATIONS:
            raise InvalidInputError(f"palm must be one of {sorted(PALM_ORIENTATIONS)} or [x, y, z], got {name!r}")
        v = np.array(PALM_ORIENTATIONS[name], dtype=float)
        return mirror_vectors(v) if side == "left" else v
    try:
        v = np.asarray(name, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError(f"palm must be a name or [x, y, z], got {name!r}") from None
    norm = float(np.linalg.norm(v)) if v.shape == (3,) and np.all(np.isfinite(v)) else 0.0
    if norm < 1e-9:
        raise InvalidInputError(f"palm must be a name or a non-zero vector [x, y, z], got {name!r}")
    return v / norm  # a vector is taken as given, for either hand


def hand_shape(name) -> dict:
    """Finger name -> array (4,) of joint angles [rad] for a named shape or a mapping in degrees.

    A mapping may give only some fingers; the others keep the ``relaxed`` shape.

    Raises
    ------
    InvalidInputError
        On an unknown shape or finger, or angles that are not 4 finite numbers.
    """
    if isinstance(name, str):
        if name not in HAND_SHAPES:
            raise InvalidInputError(f"shape must be one of {sorted(HAND_SHAPES)} or a mapping of fingers, got {name!r}")
        return {f: np.radians(np.array(a, dtype=float)) for f, a in HAND_SHAPES[name].items()}
    if not isinstance(name, dict):
        raise InvalidInputError(f"shape must be a name or a mapping of fingers to 4 angles [deg], got {name!r}")
    out = hand_shape("relaxed")
    for finger, angles in name.items():
        if finger not in FINGER_NAMES:
            raise InvalidInputError(f"shape: unknown finger {finger!r}, expected one of {FINGER_NAMES}")
        try:
            a = np.asarray(angles, dtype=float)
        except (TypeError, ValueError):
            a = np.empty(0)
        if a.shape != (4,) or not np.all(np.isfinite(a)):
            raise InvalidInputError(f"shape: {finger} must be 4 finite angles [deg], got {angles!r}")
        out[finger] = np.radians(a)
    return out


def format_vector(values) -> str:
    """A vector as written in labels and messages: ``(x, y, z)``, 3 significant digits each.

    Parameters
    ----------
    values : iterable of float

    Returns
    -------
    str

    Examples
    --------
    >>> format_vector([0.2275, -0.35, 1.3])
    '(0.228, -0.35, 1.3)'
    """
    return "(" + ", ".join(f"{v:.3g}" for v in values) + ")"


_SIDE_WORD = re.compile(r"\b(" + "|".join(SIDES) + r")\b")
#: A vector written by :func:`format_vector`: its first number, the rest.
_WRITTEN_VECTOR = re.compile(r"\((-?)(\d+(?:\.\d*)?(?:e[-+]?\d+)?)((?:, [^,()]+){2}\))")


def mirror_label(label: str) -> str:
    """The label of a target's mirror image (see :meth:`HandTarget.mirrored <asmm.gestures.program.HandTarget.mirrored>`).

    The words ``right`` and ``left`` are swapped (``chest right far``
    becomes ``chest left far``) and the ``x`` of every vector written by
    :func:`format_vector` is negated; palm names (``inward``...) and shape
    names stay, since they are read for the hand that has them.

    Parameters
    ----------
    label : str

    Returns
    -------
    str

    Examples
    --------
    >>> mirror_label("path of 2 points, chest right near to position (0.1, 0.3, 1.3), palm inward, V")
    'path of 2 points, chest left near to position (-0.1, 0.3, 1.3), palm inward, V'
    """
    def negated(match) -> str:
        sign = "" if match.group(1) or float(match.group(2)) == 0 else "-"  # 0 stays 0, as mirror_vectors gives
        return f"({sign}{match.group(2)}{match.group(3)}"

    return _WRITTEN_VECTOR.sub(negated, _SIDE_WORD.sub(lambda m: other_side(m.group(1)), label))
