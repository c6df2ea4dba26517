import logging
import time
from pathlib import Path

import numpy as np
import pytest

# an optional extra (asmm[urdf]/asmm[live]/bvhio), in the test extra that .ci/run installs: skipped only where it was not installed
pytest.importorskip("viser")

from asmm.errors import InvalidInputError  # noqa: E402
from asmm.gestures.targets import hand_shape, place_position  # noqa: E402
from asmm.kinematics.body import Character  # noqa: E402
from asmm.live.server import LiveViewer, gesture_files, is_loopback, place_names  # noqa: E402

CHARACTER = Character()
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def wrist(snapshot, side="right"):
    return CHARACTER.arm(side).frames(snapshot.q[f"{side}_arm"])[5, :3, 3]


def wait_for(condition, seconds):
    started = time.perf_counter()
    while time.perf_counter() - started < seconds:
        if condition():
            return time.perf_counter() - started
        time.sleep(0.01)
    return None


@pytest.fixture(scope="module")
def viewer(tmp_path_factory):
    viewer = LiveViewer(CHARACTER, port=0, gesture_dirs=[EXAMPLES], out_dir=tmp_path_factory.mktemp("live"))
    viewer.start_controllers(None)  # GSMM: no learning in these tests
    yield viewer
    viewer.close()


def test_it_binds_the_loopback_address_on_a_free_port(viewer):
    assert viewer.host == "127.0.0.1" and viewer.port > 0
    assert viewer.url == f"http://127.0.0.1:{viewer.port}/"
    assert is_loopback("127.0.0.1") and is_loopback("localhost") and not is_loopback("0.0.0.0")


def test_a_target_moved_through_the_api_is_reached_within_two_seconds(viewer):
    target = place_position(CHARACTER, "chest right near") + [0.0, 0.05, 0.0]
    viewer.move_target("right", target)
    took = wait_for(lambda: np.linalg.norm(wrist(viewer.snapshot()) - target) < 0.02, 2.0)
    assert took is not None, np.linalg.norm(wrist(viewer.snapshot()) - target)
    snap = viewer.snapshot()
    assert snap.distance["right"] < 0.02
    assert snap.rate_hz == pytest.approx(50.0, rel=0.2)
    assert np.allclose(viewer._gizmos["right"].position, target)  # the gizmo shows it


def test_choosers_and_expressivity(viewer):
    viewer.set_expressivity(speed=2.0, tension=0.8, fluidity=0.2)
    assert viewer.expressivity.speed == 2.0 and viewer._sliders["speed"].value == 2.0
    viewer.choose_shape("left", "fist")
    viewer.choose_place("left", "chest left near")
    target = place_position(CHARACTER, "chest left near")
    fist = hand_shape("fist")["index"]
    assert wait_for(lambda: np.linalg.norm(wrist(viewer.snapshot(), "left") - target) < 0.02
                    and np.linalg.norm(viewer.snapshot().q["left_index"] - fist) < np.radians(5), 3.0) is not None
    assert viewer._choosers["left"][2].value == "fist"
    viewer.set_expressivity()
    with pytest.raises(InvalidInputError, match="shape must be one of"):
        viewer.choose_shape("left", "claw")
    with pytest.raises(InvalidInputError, match="place must be one of"):
        viewer.choose_place("left", "the moon")
    with pytest.raises(InvalidInputError, match="position x must be between"):
        viewer.move_target("left", [9.0, 0.0, 1.0])


def test_only_the_files_of_the_given_folders_can_be_played(viewer, tmp_path):
    assert set(viewer.gestures) == {p.stem for p in EXAMPLES.glob("*.yaml")}
    with pytest.raises(InvalidInputError, match="gesture must be one of"):
        viewer.play(str(EXAMPLES / "pointing.yaml"))
    (tmp_path / "broken.yaml").write_text("gestures: 3\n")
    (tmp_path / "notes.txt").write_text("not a gesture\n")
    assert gesture_files([tmp_path]) == {}
    viewer.play("pointing")
    assert wait_for(lambda: viewer.snapshot().playing.startswith("point"), 1.0) is not None


def test_recording_writes_a_bvh_a_video_and_a_gesture_file(viewer):
    viewer.start_recording()
    viewer.move_target("right", place_position(CHARACTER, "shoulder right far"))
    time.sleep(0.6)
    files = viewer.stop_recording()
    assert set(files) == {"bvh", "video", "gesture"}
    assert all(p.stat().st_size > 0 for p in files.values())
    assert "MOTION" in files["bvh"].read_text()
    assert viewer._record.label == "Record"
    viewer.start_recording()
    viewer.move_target("left", place_position(CHARACTER, "chest left near"))
    time.sleep(0.6)
    again = viewer.stop_recording()  # a folder of its own, even within the same second
    assert again["bvh"].parent != files["bvh"].parent and files["bvh"].exists()


def test_malformed_client_messages_are_logged_and_ignored(viewer, caplog):
    import msgspec
    import viser
    from websockets.sync.client import connect

    shape = viewer._choosers["right"][2]
    before = shape.value
    hostile = [  # after the camera message a browser sends first (a client counts as connected then)
        {"type": "ViewerCameraMessage", "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [0.0, 2.0, 1.0], "fov": 0.7,
         "near": 0.01, "far": 100.0, "image_height": 480, "image_width": 640, "look_at": [0.0, 0.0, 1.0],
         "up_direction": [0.0, 0.0, 1.0]},
        {"type": "GuiUpdateMessage", "uuid": shape._impl.uuid, "updates": {"value": "../../etc/passwd"}},
        {"type": "TransformControlsUpdateMessage", "name": "/gizmo/right", "wxyz": [1.0, 0.0, 0.0, 0.0],
         "position": [float("nan"), 0.3, 1.2], "owner": ""},
        {"type": "TransformControlsUpdateMessage", "name": "/gizmo/right", "wxyz": [0.0, 0.0, 0.0, 0.0],
         "position": [0.2, 0.3, 1.2], "owner": ""},
    ]
    with caplog.at_level(logging.WARNING, logger="asmm.live"):
        with connect(f"ws://127.0.0.1:{viewer.port}", subprotocols=[f"viser-v{viser.__version__}"]) as ws:
            for message in hostile:
                ws.send(msgspec.msgpack.encode(message))
                time.sleep(0.05)
            time.sleep(0.5)
        with connect(f"ws://127.0.0.1:{viewer.port}", subprotocols=[f"viser-v{viser.__version__}"]) as ws:
            ws.send(b"\x00 not msgpack")  # this client's connection may end; the server does not
            time.sleep(0.3)
    logged = [r.getMessage() for r in caplog.records]
    assert any("ignored a shape message" in m for m in logged), logged
    assert sum("ignored a gizmo message" in m for m in logged) >= 2, logged
    assert np.all(np.isfinite(viewer.snapshot().q["right_arm"]))
    assert viewer._choosers["right"][2].value == before  # never acted on, and shown as it was
    time.sleep(0.1)
    t = viewer.snapshot().time
    assert wait_for(lambda: viewer.snapshot().time > t, 1.0) is not None  # the loop runs on


def test_the_page_says_so_before_the_controllers_start(tmp_path):
    with LiveViewer(CHARACTER, port=0, out_dir=tmp_path) as waiting:
        assert "Loading the arm maps" in waiting._status.content
        assert waiting.snapshot() is None
        with pytest.raises(InvalidInputError, match="not started yet"):
            waiting.move_target("right", [0.2, 0.3, 1.2])
    assert len(place_names()) == 30
    with pytest.raises(InvalidInputError, match="port must be"):
        LiveViewer(CHARACTER, port=70000)
