"""Gesture files: the examples, located error messages, warnings, and fuzzing."""

import ast
import dataclasses
import importlib
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from asmm.character.body import Character
from asmm.errors import GestureFileError, InvalidInputError
from asmm.gestures import gesture_file
from asmm.gestures.gesture_file import load_gesture_file, parse_gesture_text
from asmm.gestures.program import EXPRESSIVITY_PRESETS, Expressivity, Gesture, MotorProgram
from asmm.gestures.targets import HAND_SHAPES, PALM_ORIENTATIONS, hand_shape, palm_direction, place_position

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
CHARACTER = Character()


def parse(text, source="test.yaml"):
    return parse_gesture_text(text, CHARACTER, source=source)


# ---------------------------------------------------------------------- the examples
#: Example file -> number of HandTargets in each gesture (``both`` counts twice).
EXPECTED_EXAMPLES = {
    "figure11.yaml": [1, 1],
    "pointing.yaml": [3],
    "calm_energetic.yaml": [2, 2],
    "tracking.yaml": [1, 1],
    "both_hands.yaml": [2, 2, 2],
    "drawing.yaml": [1, 1],
}


def test_every_example_is_listed():
    assert sorted(p.name for p in EXAMPLES.glob("*.yaml")) == sorted(EXPECTED_EXAMPLES)


@pytest.mark.parametrize("name", sorted(EXPECTED_EXAMPLES))
def test_example_loads_without_warnings(name):
    program, warnings = load_gesture_file(EXAMPLES / name, CHARACTER)
    assert isinstance(program, MotorProgram)
    assert warnings == []
    assert [len(g.targets) for g in program.gestures] == EXPECTED_EXAMPLES[name]
    assert program.name


def test_figure11_targets():
    program, _ = load_gesture_file(EXAMPLES / "figure11.yaml", CHARACTER)
    assert program.name == "figure 11"
    right = program.gestures[0].targets[0]
    assert right.side == "right"
    np.testing.assert_allclose(right.position, place_position(CHARACTER, "chest right near"))
    np.testing.assert_allclose(right.palm, PALM_ORIENTATIONS["inward"])
    np.testing.assert_allclose(right.shape["index"], np.radians(HAND_SHAPES["V"]["index"]))
    assert right.label == "chest right near, palm inward, V"
    left = program.gestures[1].targets[0]
    assert left.side == "left"
    np.testing.assert_allclose(left.position, place_position(CHARACTER, "chin left near"))
    np.testing.assert_allclose(left.palm, PALM_ORIENTATIONS["down"])
    np.testing.assert_allclose(left.shape["index"], np.radians(HAND_SHAPES["flat"]["index"]))
    assert left.label == "chin left near, palm down, flat"


def test_a_raw_position_is_used_as_given():
    program, _ = parse(G + "      - {hand: left, position: [-0.20, 0.35, 1.35], palm: inward}\n")
    target = program.gestures[0].targets[0]
    assert target.position.tolist() == [-0.20, 0.35, 1.35]
    assert target.label == "position (-0.2, 0.35, 1.35), palm inward"
    np.testing.assert_array_equal(target.palm, [1.0, 0.0, 0.0])


def test_pointing_targets_are_coarticulated():
    program, _ = load_gesture_file(EXAMPLES / "pointing.yaml", CHARACTER)
    targets = program.gestures[0].targets
    assert [t.at for t in targets] == [0.0, 0.5, 1.0]
    assert all(t.side == "right" for t in targets)
    assert targets[0].shape is not None and targets[0].palm is not None


def test_calm_energetic_differ_only_in_expressivity():
    program, _ = load_gesture_file(EXAMPLES / "calm_energetic.yaml", CHARACTER)
    calm, energetic = program.gestures
    assert calm.expressivity == EXPRESSIVITY_PRESETS["calm"]
    assert energetic.expressivity == EXPRESSIVITY_PRESETS["energetic"]
    for a, b in zip(calm.targets, energetic.targets):
        assert a.at == b.at and a.label == b.label
        np.testing.assert_array_equal(a.position, b.position)


def test_tracking_path_is_an_m_by_4_array():
    program, _ = load_gesture_file(EXAMPLES / "tracking.yaml", CHARACTER)
    target = program.gestures[1].targets[0]
    assert target.position is None and target.moving
    assert target.path.shape == (4, 4)
    assert target.path[:, 0].tolist() == [0.0, 1.0, 2.0, 3.0]
    np.testing.assert_allclose(target.path[0, 1:], place_position(CHARACTER, "chest right far"))
    assert target.path[-1, 1:].tolist() == [0.05, 0.40, 1.30]


def test_both_gives_two_mirrored_targets_with_a_shared_sync_label():
    program, _ = load_gesture_file(EXAMPLES / "both_hands.yaml", CHARACTER)
    right, left = program.gestures[0].targets
    assert (right.side, left.side) == ("right", "left")
    assert right.sync == left.sync == "together"
    assert right.at == left.at
    np.testing.assert_array_equal(left.position, right.position * [-1, 1, 1])
    np.testing.assert_allclose(left.position, place_position(CHARACTER, "chest left far"))
    np.testing.assert_array_equal(right.palm, [-1.0, 0.0, 0.0])
    np.testing.assert_array_equal(left.palm, [1.0, 0.0, 0.0])  # inward: towards the midline for both hands
    for finger in right.shape:
        np.testing.assert_array_equal(right.shape[finger], left.shape[finger])
    assert right.label == "chest right far, palm inward, flat"
    assert left.label == "chest left far, palm inward, flat"
    # Without a sync label, the pair gets an automatic one of its own.
    auto = program.gestures[1].targets
    assert auto[0].sync == auto[1].sync == "both-1-0"


def test_both_mirrors_raw_positions_and_palm_vectors():
    program, warnings = parse("""
gestures:
  - targets:
      - {hand: both, position: [0.2, 0.35, 1.3], palm: [1, 1, 0], sync: pair}
""")
    right, left = program.gestures[0].targets
    assert right.position.tolist() == [0.2, 0.35, 1.3]
    assert left.position.tolist() == [-0.2, 0.35, 1.3]
    np.testing.assert_allclose(right.palm, np.array([1, 1, 0]) / math.sqrt(2))
    np.testing.assert_allclose(left.palm, np.array([-1, 1, 0]) / math.sqrt(2))
    assert right.label == "position (0.2, 0.35, 1.3), palm (0.707, 0.707, 0)"
    assert left.label == "position (-0.2, 0.35, 1.3), palm (-0.707, 0.707, 0)"
    assert right.sync == left.sync == "pair" and warnings == []


def test_both_mirrors_the_places_of_a_path():
    program, _ = parse("""
gestures:
  - targets:
      - hand: both
        path: [{t: 0, place: chest right near}, {t: 1, position: [0.1, 0.3, 1.3]}]
""")
    right, left = program.gestures[0].targets
    np.testing.assert_array_equal(left.path[:, 0], right.path[:, 0])
    np.testing.assert_array_equal(left.path[:, 1], -right.path[:, 1])
    np.testing.assert_array_equal(left.path[:, 2:], right.path[:, 2:])
    np.testing.assert_allclose(left.path[0, 1:], place_position(CHARACTER, "chest left near"))
    assert left.label == "path of 2 points, chest left near to position (-0.1, 0.3, 1.3)"


def test_a_path_of_via_points_is_timed_by_the_two_thirds_power_law():
    from asmm.control.trajectory import power_law_path

    program, warnings = parse("""
gestures:
  - targets:
      - hand: both
        path: [{place: chest right near}, {place: chin right far}, {position: [0.1, 0.3, 1.3]}]
""")
    right, left = program.gestures[0].targets
    points = [place_position(CHARACTER, "chest right near"), place_position(CHARACTER, "chin right far"), [0.1, 0.3, 1.3]]
    np.testing.assert_allclose(right.path, power_law_path(points))
    np.testing.assert_allclose(left.path[:, 1], -right.path[:, 1])
    assert right.label == "path through 3 points, chest right near to position (0.1, 0.3, 1.3)" and warnings == []


def test_defaults():
    program, warnings = parse("gestures: [{targets: [{hand: left, shape: fist}]}]")
    gesture = program.gestures[0]
    defaults = {f: getattr(Gesture("x", (program.gestures[0].targets[0],)), f) for f in ("hold", "timeout")}
    assert gesture.name == "gesture 1"
    assert (gesture.hold, gesture.timeout) == (defaults["hold"], defaults["timeout"])
    assert gesture.expressivity == Expressivity()
    target = gesture.targets[0]
    assert target.at == 0.0 and target.sync is None and target.position is None and target.palm is None
    assert program.name == "" and warnings == []


def test_file_name_is_the_default_program_name(tmp_path):
    path = tmp_path / "wave.yaml"
    path.write_text("gestures: [{targets: [{hand: right, palm: up}]}]")
    assert load_gesture_file(path, CHARACTER)[0].name == "wave"
    assert load_gesture_file(str(path), CHARACTER)[0].name == "wave"


def test_expressivity_mapping_keeps_neutral_values_for_missing_keys():
    program, _ = parse("""
gestures:
  - expressivity: {speed: 2}
    targets: [{hand: right, palm: up}]
  - expressivity: energetic
    targets: [{hand: right, palm: up}]
""")
    assert program.gestures[0].expressivity == Expressivity(speed=2.0)
    assert program.gestures[1].expressivity == EXPRESSIVITY_PRESETS["energetic"]


def test_custom_shape_in_degrees_and_relaxed_for_the_other_fingers():
    program, warnings = parse("gestures: [{targets: [{hand: right, shape: {index: [0, 10, 20, 30]}}]}]")
    shape = program.gestures[0].targets[0].shape
    np.testing.assert_allclose(shape["index"], np.radians([0, 10, 20, 30]))
    np.testing.assert_allclose(shape["thumb"], hand_shape("relaxed")["thumb"])
    assert warnings == []


def test_json_file_loads(tmp_path):
    path = tmp_path / "gesture.json"
    path.write_text('{"name": "j", "gestures": [{"hold": 1e-1, "targets": '
                    '[{"hand": "right", "at": 0, "position": [0.2, 0.3, 1.3], "palm": "down"}]}]}')
    program, warnings = load_gesture_file(path, CHARACTER)
    assert program.name == "j" and program.gestures[0].hold == 0.1 and warnings == []


def test_merge_keys_and_aliases():
    program, _ = parse("""
gestures:
  - targets:
      - &pose {hand: right, place: chest right far, palm: down, shape: point}
      - {<<: *pose, at: 0.5, place: shoulder right far}
""")
    first, second = program.gestures[0].targets
    assert second.at == 0.5 and second.label == "shoulder right far, palm down, point"
    np.testing.assert_array_equal(first.palm, second.palm)


def test_named_shapes_are_within_the_finger_ranges():
    text = "gestures:\n" + "".join(
        f"  - targets: [{{hand: both, shape: {name}}}]\n" for name in HAND_SHAPES
    )
    assert parse(text)[1] == []


def test_character_must_be_a_character():
    with pytest.raises(InvalidInputError, match="character must be a Character"):
        parse_gesture_text("gestures: []", character="tall")


# ---------------------------------------------------------------------- errors
G = "gestures:\n  - targets:\n"  # two lines; the targets of the first gesture start on line 3

#: (name, text, line, place in the document, what is expected, what was found), as regexes.
BAD_FILES = [
    ("unknown hand shape", G + "      - {hand: right, place: chest right near}\n      - {hand: right, shape: claw}\n",
     4, 30, r"gestures\[0\]\.targets\[1\]\.shape",
     r"a hand shape \(one of fist, flat, open, pinch, point, relaxed, V\) or a mapping of fingers", r"'claw'"),
    ("place off the list", G + "      - {hand: right, place: belly right near}\n",
     3, 30, r"gestures\[0\]\.targets\[0\]\.place", r"a place such as 'chest right near'",
     r"'belly right near': .*unknown word 'belly'"),
    ("negative hold", "gestures:\n  - hold: -0.5\n    targets: [{hand: right, palm: down}]\n",
     2, 11, r"gestures\[0\]\.hold", r"a duration in seconds >= 0", r"-0\.5"),
    ("negative at", G + "      - {hand: left, at: -1, palm: up}\n",
     3, 26, r"gestures\[0\]\.targets\[0\]\.at", r"a time in seconds from the start of the gesture >= 0", r"-1"),
    ("at too late", G + "      - {hand: left, at: 601, palm: up}\n",
     3, 26, r"gestures\[0\]\.targets\[0\]\.at", r"a time in seconds from the start of the gesture at most 600 s",
     r"601"),
    ("hold too long", "gestures:\n  - hold: 601\n    targets: [{hand: right, palm: down}]\n",
     2, 11, r"gestures\[0\]\.hold", r"a duration in seconds at most 600 s", r"601"),
    ("timeout zero", "gestures:\n  - timeout: 0\n    targets: [{hand: right, palm: down}]\n",
     2, 14, r"gestures\[0\]\.timeout", r"a duration in seconds > 0", r"0"),
    ("unknown key", "gestures:\n  - targets: [{hand: right, palm: up}]\n    colour: red\n",
     3, 5, r"gestures\[0\]", r"a key of a gesture \(name, expressivity, hold, timeout, targets\)",
     r"the unknown key 'colour'"),
    ("misspelt key", "gestures:\n  - tagets: [{hand: right, palm: up}]\n",
     2, 5, r"gestures\[0\]", r"a key of a gesture", r"the unknown key 'tagets' \(did you mean 'targets'\?\)"),
    ("string for a number", "gestures:\n  - timeout: long\n    targets: [{hand: right, palm: up}]\n",
     2, 14, r"gestures\[0\]\.timeout", r"a duration in seconds", r"'long'"),
    ("boolean for a number", G + "      - {hand: right, at: yes, palm: up}\n",
     3, 27, r"gestures\[0\]\.targets\[0\]\.at", r"a time in seconds", r"yes \(a boolean\)"),
    ("NaN", G + "      - {hand: right, position: [0.2, .nan, 1.3]}\n",
     3, 39, r"gestures\[0\]\.targets\[0\]\.position\[1\]", r"a number \(metres\)", r"\.nan, which is not a finite number"),
    ("infinite", "gestures:\n  - hold: .inf\n    targets: [{hand: right, palm: up}]\n",
     2, 11, r"gestures\[0\]\.hold", r"a duration", r"\.inf, which is not a finite number"),
    ("position of two numbers", G + "      - {hand: right, position: [0.2, 0.3]}\n",
     3, 33, r"gestures\[0\]\.targets\[0\]\.position", r"a wrist position \[x, y, z\] in metres", r"a list of 2 items"),
    ("mapping for a list", "gestures: {targets: []}\n",
     1, 11, r"gestures", r"a non-empty list of gestures", r"a mapping"),
    ("YAML syntax error", G + "      - {hand: right, palm: up\n",
     4, 1, r"YAML syntax error", r"',' or '}'", r"'<stream end>'"),
    ("bad indentation", "gestures:\n  - targets:\n    - hand: right\n   palm: up\n",
     4, 4, r"YAML syntax error", r"<block end>", r"'<block mapping start>'"),
    ("empty gestures list", "name: nothing\ngestures: []\n",
     2, 11, r"gestures", r"a non-empty list of gestures", r"an empty list"),
    ("empty targets list", "gestures:\n  - targets: []\n",
     2, 14, r"gestures\[0\]\.targets", r"a non-empty list of targets", r"an empty list"),
    ("both position and place", G + "      - hand: right\n        place: chest right near\n"
     "        position: [0.2, 0.3, 1.3]\n",
     5, 9, r"gestures\[0\]\.targets\[0\]", r"only one of place, position, path", r"both place \(line 4, column 9\)"),
    ("path times not increasing", G + "      - hand: right\n        path:\n"
     "          - {t: 0, place: chest right near}\n          - {t: 1.0, place: chest right far}\n"
     "          - {t: 0.5, place: shoulder right far}\n",
     7, 17, r"gestures\[0\]\.targets\[0\]\.path\[2\]\.t", r"a time in seconds greater than the previous time \(1 s\)",
     r"0\.5"),
    ("path beyond the longest time", G + "      - hand: right\n        path:\n"
     "          - {t: 0, place: chest right near}\n          - {t: 700, place: chest right far}\n",
     6, 17, r"gestures\[0\]\.targets\[0\]\.path\[1\]\.t", r"a time in seconds at most 600 s", r"700"),
    ("path not starting at 0", G + "      - {hand: right, path: [{t: 0.2, position: [0.2, 0.3, 1.3]}]}\n",
     3, 34, r"gestures\[0\]\.targets\[0\]\.path\[0\]\.t", r"a time in seconds equal to 0 \(a path starts at t = 0\)",
     r"0\.2"),
    ("python tag", "gestures: !!python/object/apply:os.system ['echo hi']\n",
     1, 11, r"gestures", r"plain YAML values .*no tags", r"a value tagged !!python/object/apply:os\.system"),
    ("local tag", G + "      - {hand: right, palm: !up x}\n",
     3, 29, r"gestures\[0\]\.targets\[0\]\.palm", r"plain YAML values", r"a value tagged !up"),
    ("unknown palm", G + "      - {hand: right, palm: sideways}\n",
     3, 29, r"gestures\[0\]\.targets\[0\]\.palm",
     r"a palm orientation \(one of back, down, forward, inward, outward, up\)", r"'sideways'"),
    ("zero palm vector", G + "      - {hand: right, palm: [0, 0, 0]}\n",
     3, 29, r"gestures\[0\]\.targets\[0\]\.palm", r"a name or a non-zero vector \[x, y, z\]", r"\[0, 0, 0\]"),
    ("unknown finger", G + "      - {hand: right, shape: {pinky: [0, 0, 0, 0]}}\n",
     3, 31, r"gestures\[0\]\.targets\[0\]\.shape", r"a finger \(thumb, index, middle, ring, little\)",
     r"the unknown key 'pinky'"),
    ("three finger angles", G + "      - {hand: right, shape: {index: [0, 10, 20]}}\n",
     3, 38, r"gestures\[0\]\.targets\[0\]\.shape\.index", r"4 joint angles in degrees", r"a list of 3 items"),
    ("tension out of range", "gestures:\n  - expressivity: {tension: 1.5}\n    targets: [{hand: right, palm: up}]\n",
     2, 29, r"gestures\[0\]\.expressivity\.tension", r"a number between 0 and 1", r"1\.5"),
    ("negative fluidity", "gestures:\n  - expressivity: {fluidity: -0.1}\n    targets: [{hand: right, palm: up}]\n",
     2, 30, r"gestures\[0\]\.expressivity\.fluidity", r"a number between 0 and 1", r"-0\.1"),
    ("speed zero", "gestures:\n  - expressivity: {speed: 0}\n    targets: [{hand: right, palm: up}]\n",
     2, 27, r"gestures\[0\]\.expressivity\.speed", r"a speed > 0", r"0"),
    ("unknown preset", "gestures:\n  - expressivity: furious\n    targets: [{hand: right, palm: up}]\n",
     2, 19, r"gestures\[0\]\.expressivity", r"an expressivity preset \(one of calm, energetic, neutral\)", r"'furious'"),
    ("unknown hand", G + "      - {hand: middle, palm: up}\n",
     3, 16, r"gestures\[0\]\.targets\[0\]\.hand", r"right, left or both", r"'middle'"),
    ("missing hand", G + "      - {palm: up}\n",
     3, 9, r"gestures\[0\]\.targets\[0\]", r"a 'hand' key", r"a mapping with only palm"),
    ("missing targets", "gestures:\n  - name: empty\n",
     2, 5, r"gestures\[0\]", r"a 'targets' key", r"a mapping with only name"),
    ("missing gestures", "name: lonely\n",
     1, 1, r"top level", r"a 'gestures' key", r"a mapping with only name"),
    ("target with only a hand", G + "      - {hand: right, at: 1}\n",
     3, 9, r"gestures\[0\]\.targets\[0\]", r"at least one of place, position, path, palm, shape", r"only hand, at"),
    ("top-level list", "- targets: []\n",
     1, 1, r"top level", r"a mapping with a 'gestures' list", r"a list of 1 item"),
    ("empty document", "# nothing here\n",
     1, 1, r"top level", r"a mapping with a 'gestures' list", r"an empty document"),
    ("duplicate key", G + "      - {hand: right, palm: up, palm: down}\n",
     3, 33, r"gestures\[0\]\.targets\[0\]", r"each key once", r"'palm' again \(first given at line 3, column 23\)"),
    ("null value", "gestures:\n  - hold:\n    targets: [{hand: right, palm: up}]\n",
     2, 10, r"gestures\[0\]\.hold", r"a duration", r"nothing \(null\)"),
    ("two documents", "gestures: []\n---\ngestures: []\n",
     2, 1, r"YAML syntax error", r"a single document", r"another document"),
    ("a time after via-points", G + "      - {hand: right, path: [{place: chest right near}, {t: 1, place: chin right far}]}\n",
     3, 58, r"gestures\[0\]\.targets\[0\]\.path\[1\]", r"no time, as the first point has none", r"a time"),
    ("via-points after a time", G + "      - {hand: right, path: [{t: 0, place: chest right near}, {place: chin right far}]}\n",
     3, 63, r"gestures\[0\]\.targets\[0\]\.path\[1\]", r"a 't' key", r"a mapping with only place"),
    ("one via-point", G + "      - {hand: right, path: [{place: chest right near}]}\n",
     3, 29, r"gestures\[0\]\.targets\[0\]\.path", r"at least two different via-points", r"1 point"),
]


@pytest.mark.parametrize("name, text, line, column, where, expected, found", BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_bad_file_gives_a_located_message(tmp_path, name, text, line, column, where, expected, found):
    path = tmp_path / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    pattern = rf"^{re.escape(str(path))}, line {line}, column {column}: {where}: expected {expected}.*, (but )?(got|found) .*{found}"
    with pytest.raises(GestureFileError, match=pattern):
        load_gesture_file(path, CHARACTER)


def test_the_column_points_at_the_value(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(G + "      - {hand: right, place: chest right near}\n      - {hand: right, shape: claw}\n")
    with pytest.raises(GestureFileError) as info:
        load_gesture_file(path, CHARACTER)
    assert str(info.value) == (
        f"{path}, line 4, column 30: gestures[0].targets[1].shape: expected a hand shape (one of fist, flat, open, "
        f"pinch, point, relaxed, V) or a mapping of fingers to 4 angles in degrees, got 'claw'"
    )


def test_missing_file(tmp_path):
    path = tmp_path / "nowhere.yaml"
    with pytest.raises(GestureFileError, match=rf"^{re.escape(str(path))}: no such gesture file$"):
        load_gesture_file(path, CHARACTER)


def test_directory_instead_of_a_file(tmp_path):
    with pytest.raises(GestureFileError, match="expected a gesture file, got a directory"):
        load_gesture_file(tmp_path, CHARACTER)


def test_not_utf8(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes("gestures:\n  - name: caf\xe9\n".encode("latin-1"))
    with pytest.raises(GestureFileError, match=rf"^{re.escape(str(path))}, line 2, column 14: expected UTF-8 text, "
                                               r"got the byte 0xe9"):
        load_gesture_file(path, CHARACTER)


def test_control_character(tmp_path):
    with pytest.raises(GestureFileError, match=r"^test\.yaml, line 2, column 11: YAML syntax error: .*#x0007"):
        parse("gestures:\n  - name: \x07\n")


def test_file_too_large(tmp_path, monkeypatch):
    monkeypatch.setattr(gesture_file, "MAX_FILE_SIZE", 100)
    path = tmp_path / "big.yaml"
    path.write_text("#" * 101)
    with pytest.raises(GestureFileError, match="at most 100 bytes, got a larger file"):
        load_gesture_file(path, CHARACTER)
    with pytest.raises(GestureFileError, match="at most 100 characters"):
        parse("#" * 101)


def test_deep_nesting_is_refused():
    with pytest.raises(GestureFileError, match="nested too deeply"):
        parse("gestures: " + "[" * 20000)


def test_alias_explosion_is_refused(monkeypatch):
    monkeypatch.setattr(gesture_file, "MAX_VALUES", 10_000)
    n = 200
    text = "gestures:\n  - &g {targets: [" + ", ".join(["&x {hand: right, palm: down}"] + ["*x"] * (n - 1)) + "]}\n"
    text += "".join("  - *g\n" for _ in range(n - 1))
    with pytest.raises(GestureFileError, match="at most 10000 values"):
        parse(text)


def test_not_text():
    with pytest.raises(GestureFileError, match="expected the text of a gesture file"):
        parse_gesture_text(12, CHARACTER)


# ---------------------------------------------------------------------- warnings
def test_out_of_reach_position_is_a_warning():
    program, warnings = parse(G + "      - {hand: right, position: [0.2, 1.5, 1.3]}\n")
    assert isinstance(program, MotorProgram)
    assert len(warnings) == 1
    assert re.match(r"test\.yaml, line 3, column 33: gestures\[0\]\.targets\[0\]\.position: out of reach: "
                    r"the right wrist target .* m is 1\.51 m from the right shoulder, farther than the arm's length",
                    warnings[0])


def test_out_of_reach_place_for_both_warns_for_each_hand():
    _, warnings = parse(G + "      - {hand: both, place: chest left far}\n")
    assert len(warnings) == 2
    assert "right wrist" in warnings[0] and "mirror for the left hand" in warnings[1]


def test_out_of_reach_path_point_is_a_warning():
    _, warnings = parse(G + "      - hand: left\n        path:\n          - {t: 0, place: chest left near}\n"
                        "          - {t: 1, position: [1.0, 0.4, 1.3]}\n")
    assert len(warnings) == 1
    assert warnings[0].startswith("test.yaml, line 6, column 13: gestures[0].targets[0].path[1]: out of reach")


def test_angle_outside_the_joint_range_is_a_warning():
    _, warnings = parse(G + "      - {hand: right, shape: {index: [0, 120, 0, 0]}}\n")
    assert len(warnings) == 1 and "mcp_flexion = 120 deg is outside the right index's range" in warnings[0]


def test_sync_at_different_times_is_a_warning():
    _, warnings = parse(G + "      - {hand: right, palm: up, sync: s}\n"
                            "      - {hand: left, at: 0.5, palm: up, sync: s}\n")
    assert len(warnings) == 1 and "handed over at 0 s and 0.5 s" in warnings[0]


def test_path_longer_than_the_timeout_is_a_warning():
    _, warnings = parse("gestures:\n  - timeout: 1\n    targets:\n      - hand: right\n"
                        "        path: [{t: 0, place: chest right near}, {t: 3, place: chest right far}]\n")
    assert len(warnings) == 1 and "may stop tracking it early" in warnings[0]


# ---------------------------------------------------------------------- the documentation
DOC = (ROOT / "docs" / "gestures.md").read_text(encoding="utf-8")


def test_documented_tables_match_the_code():
    for name, e in EXPRESSIVITY_PRESETS.items():
        assert f"| `{name}` | {e.speed} | {e.tension} | {e.fluidity} |" in DOC
    for name, fingers in HAND_SHAPES.items():
        cells = " | ".join(", ".join(f"{a:g}" for a in fingers[f])
                           for f in ("thumb", "index", "middle", "ring", "little"))
        assert f"| `{name}` | {cells} |" in DOC
    for name in PALM_ORIENTATIONS:
        right, left = ("(" + ", ".join(f"{v:g}" for v in palm_direction(name, side) + 0.0) + ")"
                       for side in ("right", "left"))
        assert f"| `{name}` | {right} | {left} |" in DOC
    defaults = {f.name: f.default for f in dataclasses.fields(Gesture)}
    rows = {line.split("|")[1].strip(): line for line in DOC.splitlines() if line.startswith("| `")}
    assert rows["`hold`"].rstrip().endswith(f"| {defaults['hold']:g} |")
    assert rows["`timeout`"].rstrip().endswith(f"| {defaults['timeout']:g} |")


def test_documented_messages_are_real(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    blocks = re.findall(r"```yaml\n(.*?)```", DOC, re.S)
    complete = [b for b in blocks if b.startswith(("name:", "gestures:"))]
    assert len(complete) == 3
    first, bad, far = complete
    Path("first.yaml").write_text(first)
    assert load_gesture_file("first.yaml", CHARACTER)[1] == []
    Path("bad.yaml").write_text(bad)
    with pytest.raises(GestureFileError) as info:
        load_gesture_file("bad.yaml", CHARACTER)
    assert f"\n{info.value}\n" in DOC
    Path("far.yaml").write_text(far)
    warnings = load_gesture_file("far.yaml", CHARACTER)[1]
    assert len(warnings) == 1 and f"\n{warnings[0]}\n" in DOC


# ---------------------------------------------------------------------- fuzzing
def check_outcome(text):
    """parse_gesture_text returns (MotorProgram, list of str) or raises a located GestureFileError, nothing else."""
    try:
        result = parse_gesture_text(text, CHARACTER, source="fuzz.yaml")
    except GestureFileError as error:
        message = str(error)
        assert message.startswith("fuzz.yaml")
        assert "unexpected error" not in message, message
        return None
    program, warnings = result
    assert isinstance(program, MotorProgram)
    assert isinstance(warnings, list) and all(isinstance(w, str) for w in warnings)
    return result


FUZZ = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
EXAMPLE_TEXTS = [p.read_text(encoding="utf-8") for p in sorted(EXAMPLES.glob("*.yaml"))]
INTERESTING = [
    "-1", "0", "1e3", "1.5", ".nan", "-.inf", "yes", "null", "~", "[]", "{}", "''", "[1, 2, 3]", "[0, 0, 0]",
    "!!python/object:os.system", "!!binary aGk=", "&a x", "*a", "chest", "chest right far", "both", "V", "claw",
    "{t: 0, place: chest right near}", "2024-01-01", "0x1F", "1:30", "99999999999999999999999999999", "'\\x00'",
]


@FUZZ
@given(st.text())
def test_fuzz_random_text(text):
    check_outcome(text)


@st.composite
def mutated_examples(draw):
    text = draw(st.sampled_from(EXAMPLE_TEXTS))
    for _ in range(draw(st.integers(1, 4))):
        operation = draw(st.sampled_from(
            ["delete", "insert", "replace", "delete_line", "duplicate_line", "swap_lines", "swap_values", "value"]
        ))
        lines = text.split("\n")
        values = list(re.finditer(r"(?<=: )[^\n,}\]]+", text))
        if operation in ("delete", "insert", "replace"):
            i = draw(st.integers(0, max(len(text) - 1, 0)))
            char = draw(st.sampled_from(list(":-[]{},#&*!|>'\"\n \t0.5-9ab")) | st.characters())
            if operation == "delete":
                text = text[:i] + text[i + 1:]
            elif operation == "insert":
                text = text[:i] + char + text[i:]
            else:
                text = text[:i] + char + text[i + 1:]
        elif operation in ("delete_line", "duplicate_line", "swap_lines"):
            i = draw(st.integers(0, len(lines) - 1))
            j = draw(st.integers(0, len(lines) - 1))
            if operation == "delete_line":
                del lines[i]
            elif operation == "duplicate_line":
                lines.insert(j, lines[i])
            else:
                lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
        elif values:
            a = draw(st.sampled_from(values))
            if operation == "swap_values":
                b = draw(st.sampled_from(values))
                first, second = sorted((a, b), key=lambda m: m.start())
                if first.end() <= second.start():
                    text = (text[:first.start()] + second.group() + text[first.end():second.start()]
                            + first.group() + text[second.end():])
            else:
                text = text[:a.start()] + draw(st.sampled_from(INTERESTING)) + text[a.end():]
    return text


@FUZZ
@given(mutated_examples())
def test_fuzz_mutated_examples(text):
    check_outcome(text)


KEYS = ("name", "gestures", "expressivity", "hold", "timeout", "targets", "hand", "at", "place", "position", "path",
        "palm", "shape", "sync", "t", "speed", "tension", "fluidity", "thumb", "index", "bogus")
NAMES = ("right", "left", "both", "chest right near", "shoulder left far", "belly", "down", "inward", "V", "fist",
         "calm", "energetic", "neutral", "claw", "")
SCALARS = (st.none() | st.booleans() | st.integers(-10**6, 10**6) | st.integers() | st.floats()
           | st.text(max_size=12) | st.sampled_from(NAMES) | st.floats(-2, 2))
STRUCTURES = st.recursive(
    SCALARS,
    lambda children: st.lists(children, max_size=5) | st.dictionaries(st.sampled_from(KEYS) | st.text(max_size=6),
                                                                         children, max_size=6),
    max_leaves=40,
)
PLACES = ("chest right near", "shoulder right far", "chin centre", "near waist left", "chest left far", "belly")


def mostly(valid, invalid):
    """Valid values seven times out of eight, so that generated documents often get deep into the format."""
    return st.integers(0, 7).flatmap(lambda k: invalid if k == 3 else valid)


NUMBER = mostly(st.floats(0, 3) | st.integers(0, 3), SCALARS)
POSITION = mostly(st.lists(st.floats(-1, 2), min_size=3, max_size=3), STRUCTURES)


@st.composite
def paths(draw):
    steps = draw(st.lists(st.floats(0.01, 2), max_size=4))
    times = np.cumsum([0.0] + steps).tolist()
    if draw(st.integers(0, 9)) == 0:
        times = draw(st.lists(NUMBER, min_size=1, max_size=4))
    points = []
    for t in times:
        where = draw(st.sampled_from(("place", "position")))
        points.append({"t": t, where: draw(st.sampled_from(PLACES)) if where == "place" else draw(POSITION)})
    return points


WRIST = st.one_of(
    st.just({}),
    st.fixed_dictionaries({"place": mostly(st.sampled_from(PLACES), SCALARS)}),
    st.fixed_dictionaries({"position": POSITION}),
    st.fixed_dictionaries({"path": mostly(paths(), STRUCTURES)}),
)
PALM = mostly(st.sampled_from(sorted(PALM_ORIENTATIONS)) | st.lists(st.floats(-1, 1), min_size=3, max_size=3),
              SCALARS | STRUCTURES)
SHAPE = mostly(
    st.sampled_from(sorted(HAND_SHAPES))
    | st.dictionaries(st.sampled_from(("thumb", "index", "ring")),
                      st.lists(st.floats(-30, 120), min_size=4, max_size=4), min_size=1),
    SCALARS | STRUCTURES,
)
TARGET_PARTS = st.fixed_dictionaries(
    {"hand": mostly(st.sampled_from(("right", "left", "both")), SCALARS)},
    optional={"at": NUMBER, "palm": PALM, "shape": SHAPE, "sync": mostly(st.sampled_from(("a", "b")), SCALARS)},
)
#: A target: its parts, plus at most one of place, position, path (or, now and then, junk keys).
TARGET = st.builds(lambda wrist, parts: {**parts, **wrist},
                   mostly(WRIST, STRUCTURES.filter(lambda x: isinstance(x, dict))), TARGET_PARTS)
GESTURE = st.fixed_dictionaries(
    {"targets": mostly(st.lists(TARGET, min_size=1, max_size=4), STRUCTURES)},
    optional={"name": mostly(st.text(max_size=10), SCALARS), "hold": NUMBER, "timeout": NUMBER,
              "expressivity": mostly(st.sampled_from(sorted(EXPRESSIVITY_PRESETS))
                                     | st.dictionaries(st.sampled_from(("speed", "tension", "fluidity")),
                                                       st.floats(0.05, 1), max_size=3),
                                     SCALARS | STRUCTURES)},
)
DOCUMENTS = (STRUCTURES
             | st.fixed_dictionaries({"gestures": STRUCTURES}, optional={"name": SCALARS})
             | st.fixed_dictionaries({"gestures": st.lists(GESTURE, max_size=3)}, optional={"name": SCALARS}))


@FUZZ
@given(DOCUMENTS, st.booleans())
def test_fuzz_generated_structures(document, flow):
    text = yaml.safe_dump(document, default_flow_style=flow, allow_unicode=True)
    check_outcome(text)


@settings(max_examples=50, deadline=None)
@given(st.lists(GESTURE, min_size=1, max_size=3))
def test_fuzz_json_documents(gestures):
    check_outcome(json.dumps({"gestures": gestures}))


@pytest.mark.parametrize("text", ["010", "1:30", "1_0", "0x10"])
def test_yaml_1_1_number_forms_are_refused(text):
    doc = f"gestures:\n  - hold: {text}\n    targets:\n      - hand: right\n        shape: fist\n"
    with pytest.raises(GestureFileError, match=r"line 2, column 11: gestures\[0\]\.hold: .*plain decimal number"):
        parse_gesture_text(doc)


def test_huge_coordinates_are_refused_where_they_are():
    doc = "gestures:\n  - targets:\n      - hand: right\n        position: [1e300, 0, 1]\n"
    with pytest.raises(GestureFileError, match=r"line 4, column 20: .*position\[0\]: expected a number \(metres\) between"):
        parse_gesture_text(doc)


# ---------------------------------------------------------------------- the modules
GESTURES = ROOT / "src" / "asmm" / "gestures"
GESTURE_MODULES = sorted(p.stem for p in GESTURES.glob("*.py") if p.stem != "__init__")


def relative_imports(name):
    """(module, names) of each ``from .x import ...`` and ``from ..x import ...`` of ``asmm.gestures.<name>``."""
    tree = ast.parse((GESTURES / f"{name}.py").read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = "asmm.gestures" if node.level == 1 else "asmm"
            yield f"{base}.{node.module}" if node.module else base, [a.name for a in node.names]


@pytest.mark.parametrize("name", GESTURE_MODULES)
def test_gesture_modules_are_small_and_import_only_public_names(name):
    module = importlib.import_module(f"asmm.gestures.{name}")
    assert len((GESTURES / f"{name}.py").read_text(encoding="utf-8").splitlines()) <= 500
    assert module.__doc__ and module.__all__
    assert all(hasattr(module, n) and not n.startswith("_") for n in module.__all__)
    for source, names in relative_imports(name):
        exported = getattr(importlib.import_module(source), "__all__", ())
        assert [n for n in names if n not in exported] == [], f"{name} imports names {source} does not export"


# ---------------------------------------------------------------------- rest targets
def test_a_rest_target_for_both_hands():
    program, warnings = parse("gestures:\n  - targets:\n      - {hand: both, rest: true}\n")
    targets = program.gestures[0].targets
    assert warnings == [] and [t.side for t in targets] == ["right", "left"]
    assert all(t.rest and t.position is None and t.palm is None for t in targets)
    assert all(np.allclose(t.shape["index"], hand_shape("relaxed")["index"]) for t in targets)
    assert targets[0].sync == targets[1].sync and targets[0].label == "rest"
    shaped, _ = parse("gestures:\n  - targets:\n      - {hand: right, rest: true, shape: fist}\n")
    np.testing.assert_allclose(shaped.gestures[0].targets[0].shape["index"], hand_shape("fist")["index"])


@pytest.mark.parametrize(
    "target, message",
    [
        ("{hand: right, rest: true, place: chest right near}", r"line 3, column 35: gestures\[0\]\.targets\[0\]: expected no place, position, path or palm with rest: true, got place"),
        ("{hand: right, rest: true, palm: up}", r"line 3, column 35: .*expected no place, position, path or palm with rest: true, got palm"),
        ("{hand: right, rest: false}", r"line 3, column 9: .*expected at least one of place, position, path, palm, shape, or rest: true"),
        ("{hand: right, rest: yes}", r"line 3, column 29: gestures\[0\]\.targets\[0\]\.rest: expected true or false, got yes \(a boolean\)"),
        ("{hand: right, rest: 'true'}", r"line 3, column 29: .*rest: expected true or false, got 'true'"),
    ],
)
def test_bad_rest_targets(target, message):
    with pytest.raises(GestureFileError, match=message):
        parse(f"gestures:\n  - targets:\n      - {target}\n")
