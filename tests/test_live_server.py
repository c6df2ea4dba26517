import logging
import time
from pathlib import Path

import numpy as np
import pytest

# an optional extra (asmm[urdf]/asmm[live]/bvhio), in the test extra that .ci/run installs: skipped only where it was not installed
pytest.importorskip("viser")

from asmm.errors import InvalidInputError  # noqa: E402
from asmm.gestures.targets import hand_shape, place_position  # noqa: E402
from asmm.character.body import Character  # noqa: E402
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
    assert any("refused a client's value of a control: '../../etc/passwd' is not one of its 7 options" in m
               for m in logged), logged
    assert sum("ignored a gizmo message" in m for m in logged) >= 2, logged
    assert np.all(np.isfinite(viewer.snapshot().q["right_arm"]))
    assert viewer._choosers["right"][2].value == before  # never acted on, and shown as it was
    time.sleep(0.1)
    t = viewer.snapshot().time
    assert wait_for(lambda: viewer.snapshot().time > t, 1.0) is not None  # the loop runs on


def _handshake(port, headers):
    """The status of a websocket upgrade (and of a page request) to the viewer with these extra headers."""
    import http.client
    import socket

    import viser
    from websockets.exceptions import InvalidStatus
    from websockets.sync.client import connect

    page = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
    page.putrequest("GET", "/", skip_host=True)
    for name, value in headers.items():
        page.putheader(name, value)
    if "Host" not in headers:
        page.putheader("Host", f"127.0.0.1:{port}")
    page.endheaders()
    page_status = page.getresponse().status
    page.close()
    try:
        host = headers.get("Host", f"127.0.0.1:{port}")
        with connect(f"ws://{host}", sock=socket.create_connection(("127.0.0.1", port), timeout=5),
                     subprotocols=[f"viser-v{viser.__version__}"], origin=headers.get("Origin"), open_timeout=5) as ws:
            ws.close()
        return page_status, 101
    except InvalidStatus as exc:
        return page_status, exc.response.status_code


def test_only_the_viewers_own_origin_and_host_are_answered(viewer, caplog):
    port = viewer.port
    with caplog.at_level(logging.WARNING, logger="asmm.live"):
        assert _handshake(port, {}) == (200, 101)  # no Origin: not a browser (the host is right)
        for own in (f"http://127.0.0.1:{port}", f"http://localhost:{port}"):
            assert _handshake(port, {"Origin": own}) == (200, 101)
        assert _handshake(port, {"Origin": "http://evil.example"}) == (403, 403)  # another page the user visits
        assert _handshake(port, {"Origin": f"http://127.0.0.1:{port + 1}"}) == (403, 403)  # another local server
        assert _handshake(port, {"Origin": "null"}) == (403, 403)
        assert _handshake(port, {"Host": "evil.example"}) == (403, 403)  # DNS rebinding
        assert _handshake(port, {"Host": f"evil.example:{port}", "Origin": f"http://evil.example:{port}"}) == (403, 403)
    logged = [r.getMessage() for r in caplog.records]
    assert any("origin 'http://evil.example'" in m for m in logged) and any("host 'evil.example'" in m for m in logged)


def test_an_origin_allowed_on_purpose_is_answered(tmp_path):
    with pytest.raises(InvalidInputError, match="allowed origin"):
        LiveViewer(CHARACTER, port=0, out_dir=tmp_path, allowed_origins=["javascript:alert(1)"])
    with LiveViewer(CHARACTER, port=0, out_dir=tmp_path, allowed_origins=["http://Studio.example:9000/"]) as other:
        assert _handshake(other.port, {"Origin": "http://studio.example:9000"}) == (200, 101)
        assert _handshake(other.port, {"Origin": "http://evil.example"}) == (403, 403)


def test_a_client_changes_only_the_values_of_the_controls(viewer, caplog):
    import msgspec
    import viser
    from websockets.sync.client import connect

    record = viewer._record_button if hasattr(viewer, "_record_button") else None
    shape = viewer._choosers["right"][2]
    speed = viewer._sliders["speed"]
    speed_before = speed.value
    options, callbacks = shape.options, list(shape._impl.update_cb)
    camera = {"type": "ViewerCameraMessage", "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [0.0, 2.0, 1.0], "fov": 0.7,
              "near": 0.01, "far": 100.0, "image_height": 480, "image_width": 640, "look_at": [0.0, 0.0, 1.0],
              "up_direction": [0.0, 0.0, 1.0]}
    hostile = [
        {"type": "GuiUpdateMessage", "uuid": shape._impl.uuid, "updates": {"update_cb": "not callable"}},
        {"type": "GuiUpdateMessage", "uuid": shape._impl.uuid, "updates": {"options": ["pwned"], "label": "pwned"}},
        {"type": "GuiUpdateMessage", "uuid": shape._impl.uuid, "updates": {"value": "fist", "options": ["fist"]}},
        {"type": "GuiUpdateMessage", "uuid": speed._impl.uuid, "updates": {"value": 1e9}},  # beyond the slider
        {"type": "GuiUpdateMessage", "uuid": shape._impl.uuid, "updates": {"value": "claw"}},  # not among the choices
    ]
    with caplog.at_level(logging.WARNING, logger="asmm.live"):
        with connect(f"ws://127.0.0.1:{viewer.port}", subprotocols=[f"viser-v{viser.__version__}"]) as ws:
            for message in [camera, *hostile]:
                ws.send(msgspec.msgpack.encode(message))
                time.sleep(0.05)
            time.sleep(0.5)
    assert shape.options == options and shape.label == "Shape"  # the page is the same for every tab
    assert list(shape._impl.update_cb) == callbacks and all(callable(cb) for cb in shape._impl.update_cb)
    assert shape.value == "fist"  # the value a user may choose was taken, the options with it were not
    assert speed.value == speed_before and viewer.expressivity.speed < 10.0  # no value a user could not give
    assert sum("refused a client's value of a control" in r.getMessage() for r in caplog.records) == 2
    assert record is None or callable(record._impl.update_cb[0])
    logged = [r.getMessage() for r in caplog.records]
    assert sum("refused a client's change" in m for m in logged) == 1, logged  # once per client


def test_a_malformed_message_is_one_line_of_the_log(viewer, caplog):
    import viser
    from websockets.sync.client import connect

    with caplog.at_level(logging.INFO):
        for raw in (b"\x00 not msgpack", b"\x81\xa4type\xa9\x1b[31mNoSuch"):  # garbage; an unknown type with an escape
            with connect(f"ws://127.0.0.1:{viewer.port}", subprotocols=[f"viser-v{viser.__version__}"]) as ws:
                ws.send(raw)
                time.sleep(0.3)
    closed = [r for r in caplog.records if "closed a client's connection after a malformed message" in r.getMessage()]
    assert len(closed) == 2 and not any(r.exc_info for r in caplog.records)  # no traceback anywhere
    assert all("\x1b" not in r.getMessage() for r in caplog.records)  # nor a client's escape sequence


def test_bad_host_and_out_are_refused_at_start(tmp_path):
    from asmm.live.server import check_host

    assert check_host("127.0.0.1") == "127.0.0.1" and check_host("localhost") == "localhost"
    for host in ("999.1.1.1", "no-such-host.invalid", "", 42):
        with pytest.raises(InvalidInputError, match="host"):
            check_host(host)
    with pytest.raises(InvalidInputError, match="cannot be bound"):
        check_host("10.255.255.1")  # an address of no interface of this machine
    started = time.perf_counter()
    with pytest.raises(InvalidInputError, match="host"):
        LiveViewer(CHARACTER, host="999.1.1.1", port=0, out_dir=tmp_path)
    assert time.perf_counter() - started < 10.0  # it used to try 1,000 ports in turn
    (tmp_path / "a file").write_text("kept")
    for out in (tmp_path / "a file", Path("/dev/null")):
        with pytest.raises(InvalidInputError, match="out_dir must be a directory"):
            LiveViewer(CHARACTER, port=0, out_dir=out)
    assert (tmp_path / "a file").read_text() == "kept"


def test_the_page_says_so_before_the_controllers_start(tmp_path):
    with LiveViewer(CHARACTER, port=0, out_dir=tmp_path) as waiting:
        assert "Loading the arm maps" in waiting._status.content
        assert waiting.snapshot() is None
        with pytest.raises(InvalidInputError, match="not started yet"):
            waiting.move_target("right", [0.2, 0.3, 1.2])
    assert len(place_names()) == 30
    with pytest.raises(InvalidInputError, match="port must be"):
        LiveViewer(CHARACTER, port=70000)
