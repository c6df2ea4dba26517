"""Warnings about gesture files: things that are legal but probably not meant.

Each function looks at a target or a gesture that has been read, and adds
located warnings with :meth:`~asmm.gestures.yaml_nodes.NodeReader.warn`:

* a wrist target out of the arm's reach (:func:`warn_out_of_reach`);
* a finger angle outside its joint range (:func:`warn_shape_out_of_range`);
* a sync label shared by targets handed over at different times (:func:`warn_sync_apart`);
* a path that lasts longer than its gesture can go on (:func:`warn_path_beyond_timeout`).
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from ..character.arm import chain_name
from ..character.body import Character
from ..character.hand import FINGER_JOINT_NAMES, THUMB_JOINT_NAMES
from .program import Gesture, HandTarget
from .targets import format_vector
from .yaml_nodes import NodeReader

__all__ = ["warn_out_of_reach", "warn_shape_out_of_range", "warn_sync_apart", "warn_path_beyond_timeout"]


#: Character -> side -> (shoulder, reach), so that a file of 20,000 gestures does not recompute them for each target.
_REACHES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _shoulder_and_reach(character: Character, side: str) -> tuple:
    """The shoulder position (a list) and the arm's reach of ``side``, computed once per character and side."""
    cache = _REACHES.setdefault(character, {})
    if side not in cache:
        cache[side] = (character.arm(side).base[:3, 3].tolist(), character.arm_reach(side))
    return cache[side]


def warn_out_of_reach(reader: NodeReader, character: Character, target: HandTarget, points: list,
                      mirrored: bool = False) -> None:
    """Warn about each wrist point of ``target`` farther from its shoulder than the arm's length.

    Parameters
    ----------
    reader : NodeReader
        Where the warnings go.
    character : Character
        Whose arms decide what is in reach.
    target : HandTarget
        A target with a position or a path.
    points : list of (node, str)
        The node and the place in the document of each wrist point: one for
        a position, one per row of a path.
    mirrored : bool
        Whether ``target`` is the left hand's mirror image of the target
        written (``hand: both``), which the message says.
    """
    positions = [target.position] if target.path is None else list(target.path[:, 1:])
    side = target.side
    shoulder, reach = _shoulder_and_reach(character, side)
    for position, (node, where) in zip(positions, points):
        distance = math.dist(np.asarray(position, dtype=float).tolist(), shoulder)
        if distance > reach + 1e-9:
            copy = " (its mirror for the left hand)" if mirrored else ""
            reader.warn(node, where,
                        f"out of reach{copy}: the {side} wrist target {format_vector(position)} m is {distance:.3g} m "
                        f"from the {side} shoulder, farther than the arm's length of {reach:.3g} m; "
                        f"the hand will stop short")


def warn_shape_out_of_range(reader: NodeReader, character: Character, target: HandTarget, node, angle_nodes: dict,
                            where: str) -> None:
    """Warn about the finger angles of ``target`` outside the joint ranges of the character.

    Parameters
    ----------
    reader : NodeReader
    character : Character
    target : HandTarget
        A target with a shape.
    node : yaml.Node
        The shape's node, for the fingers the file does not give.
    angle_nodes : dict of finger name to list of yaml.Node
        The angle nodes of the fingers the file gives.
    where : str
        The shape's place in the document.
    """
    side = target.side
    for finger, angles in target.shape.items():
        chain = character.chains[chain_name(side, finger)]
        joints = THUMB_JOINT_NAMES if finger == "thumb" else FINGER_JOINT_NAMES
        for k, angle in enumerate(angles):
            low, high = chain.lower[k], chain.upper[k]
            if angle < low - 1e-9 or angle > high + 1e-9:
                located = (angle_nodes[finger][k], f"{where}.{finger}[{k}]") if finger in angle_nodes else (node, where)
                reader.warn(*located,
                            f"{joints[k]} = {math.degrees(angle):.4g} deg is outside the {side} {finger}'s "
                            f"range [{math.degrees(low):.4g}, {math.degrees(high):.4g}] deg; "
                            f"the target will be clipped to the range")


def warn_sync_apart(reader: NodeReader, target: HandTarget, node, where: str, syncs: dict) -> None:
    """Warn when ``target`` shares its sync label with a target of its gesture handed over at another time.

    Parameters
    ----------
    reader : NodeReader
    target : HandTarget
        A target with a sync label.
    node : yaml.Node
        Where to locate the warning.
    where : str
    syncs : dict of str to HandTarget
        The first target of the gesture with each label; ``target`` is added
        when it is the first.
    """
    first = syncs.setdefault(target.sync, target)
    if first is not target and first.at != target.at:
        reader.warn(node, where,
                    f"sync {target.sync!r} is shared by targets handed over at {first.at:g} s and {target.at:g} s; "
                    f"only targets handed over at the same time arrive together")


def warn_path_beyond_timeout(reader: NodeReader, gesture: Gesture, paths: list) -> None:
    """Warn about paths that end after ``gesture`` may have gone on.

    The gesture goes on at the latest ``timeout`` after its last hand-over,
    whether its moving targets are still being tracked or not.

    Parameters
    ----------
    reader : NodeReader
    gesture : Gesture
    paths : list of (HandTarget, yaml.Node, str)
        Each moving target of the gesture, with the node and the place of its path.
    """
    deadline = max(t.at for t in gesture.targets) + gesture.timeout
    for target, node, where in paths:
        end = target.at + target.path_end
        if end > deadline + 1e-9:
            reader.warn(node, where,
                        f"the path ends {end:g} s after the gesture's start, but the gesture goes on at the latest "
                        f"{deadline:g} s after its start (timeout {gesture.timeout:g} s after the last target is "
                        f"handed over), so the {target.side} hand may stop tracking it early")
