"""The live viewer: a viser web page showing the character, and the controls that give it targets.

:class:`LiveViewer` serves a page (viser's bundled client, no network needed)
where every open tab sees the same character:

* the figure of the video (:mod:`asmm.live.meshes`), posed after every control
  step of a :class:`~asmm.gestures.wall_clock.WallClock`, with the wrist
  trails and the targets;
* a transform gizmo per hand: its position is the wrist's target (tracked
  while dragged), its blue (z) axis the direction the palm should face;
* per hand a named-place, a palm and a hand-shape chooser; expressivity
  sliders (speed, tension, fluidity) for what is given from the page;
* a button per gesture file of the folders given at start (the page never
  names a file: it can play only those);
* a record button writing what was played as BVH, MP4 and a gesture file
  that replays it (:mod:`asmm.live.recording`);
* the loop's numbers: control rate achieved, step time, distance to target.

Values from a client are checked before use; a malformed one is ignored
with a log line.  The same actions are methods of :class:`LiveViewer`, for
programs and tests.
"""

from __future__ import annotations

import collections
import functools
import ipaddress
import logging
import socket
import threading
import time
import warnings
from pathlib import Path

import numpy as np

from ..character.arm import REFERENCE_HEIGHT, SIDES
from ..character.body import Character
from ..character.hand import PALM_NORMALS
from ..errors import InvalidInputError
from ..fileio import check_output_folder
from ..gestures.gesture_file import load_gesture_file
from ..gestures.program import Expressivity, HandTarget
from ..gestures.scheduler import Scheduler
from ..gestures.targets import (HAND_SHAPES, PALM_ORIENTATIONS, PLACE_DEPTHS, PLACE_HEIGHTS, PLACE_SIDES, hand_shape,
                                palm_direction, place_position)
from ..gestures.wall_clock import WallClock
from ..validation import check_positive
from .meshes import LimbMeshes, body_meshes, colour_u8
from .origins import OneLineErrors, OriginPolicy, guarded_serving, user_updates_only

__all__ = ["LiveViewer", "is_loopback", "gesture_files", "default_gesture_dirs", "place_names", "WORKSPACE",
           "DEFAULT_HOST", "DEFAULT_PORT", "DEFAULT_OUT_DIR"]

log = logging.getLogger("asmm.live")

#: The address the viewer serves on by default: loopback, only this machine can connect.
DEFAULT_HOST = "127.0.0.1"
#: The viewer's port by default.
DEFAULT_PORT = 8080
#: Where the viewer writes recordings by default.
DEFAULT_OUT_DIR = "out/live"
#: Where a target may be [m]: (x, y, z) ranges about the character (a value outside is refused).
WORKSPACE = ((-1.5, 1.5), (-1.5, 1.5), (0.0, 2.5))
# viser warns of a client's value that does not match a message's annotation by printing the value as it came
# (terminal escapes included); such a message is refused on one line of the log instead (OneLineErrors)
warnings.filterwarnings("ignore", message=r"\[viser\] .* does not match annotation", category=UserWarning)

#: Seconds of wrist trail drawn.
TRAIL_SECONDS = 1.5
#: Smallest turn of a gizmo [rad] that gives a new palm target while dragging.
_PALM_STEP = np.radians(5.0)
_GESTURE_SUFFIXES = (".yaml", ".yml", ".json")


def _viser():
    try:
        import viser
    except ImportError:
        raise InvalidInputError("the live viewer needs viser: pip install 'asmm[live]'") from None
    return viser


def is_loopback(host: str) -> bool:
    """Whether ``host`` is a loopback address or ``localhost`` (only this machine can connect).

    Examples
    --------
    >>> is_loopback("127.0.0.1"), is_loopback("::1"), is_loopback("0.0.0.0")
    (True, True, False)
    """
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def check_host(host: str) -> str:
    """``host`` if a server can be bound to it on this machine (a name that resolves, an address of one of its interfaces).

    Raises
    ------
    InvalidInputError
        Naming the address and why it cannot be bound (viser would otherwise try 1,000 ports in turn).
    """
    if not isinstance(host, str) or not host.strip():
        raise InvalidInputError(f"host must be an address or a name of this machine, got {host!r}")
    try:
        infos = socket.getaddrinfo(host, None, type=socket.SOCK_STREAM)
    except (OSError, UnicodeError) as exc:
        raise InvalidInputError(f"host must be an address or a name of this machine, got {host!r} "
                                f"({getattr(exc, 'strerror', None) or exc})") from None
    error = None
    for family, kind, protocol, _, address in infos:
        with socket.socket(family, kind, protocol) as probe:
            try:
                probe.bind((address[0], 0))
                return host
            except OSError as exc:
                error = exc
    raise InvalidInputError(f"host {host!r} cannot be bound on this machine ({error.strerror if error else 'no address'})")


def default_gesture_dirs() -> list:
    """The folders played from without ``--gestures``: the ``examples`` folder beside the sources, if there is one."""
    examples = Path(__file__).resolve().parents[3] / "examples"
    return [examples] if examples.is_dir() else []


def place_names() -> list:
    """Every named place, ``"chest right near"`` style (height, side, depth)."""
    return [f"{h} {s} {d}" for h in PLACE_HEIGHTS for s in PLACE_SIDES for d in PLACE_DEPTHS]


def gesture_files(folders) -> dict:
    """The gesture files of ``folders`` (not their sub-folders) that load: button label -> (path, program).

    A file that does not load is left out with a log line; a label seen
    twice gets its folder's name too.
    """
    out = {}
    for folder in dict.fromkeys(Path(f).resolve() for f in folders):  # each folder once
        if not folder.is_dir():
            raise InvalidInputError(f"gesture folder {str(folder)!r} is not a folder")
        for path in sorted(folder.iterdir()):
            if path.suffix.lower() not in _GESTURE_SUFFIXES or not path.is_file():
                continue
            try:
                program, _ = load_gesture_file(path)
            except Exception as exc:
                log.warning("gesture file %s left out: %s", path, exc)
                continue
            label = path.stem if path.stem not in out else f"{folder.name}/{path.stem}"
            out[label] = (path.resolve(), program)
    return out


def _finite(values, n: int, what: str) -> np.ndarray:
    try:
        array = np.array(values, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{what} must be {n} numbers, got {values!r}") from None
    if array.shape != (n,) or not np.all(np.isfinite(array)):
        raise InvalidInputError(f"{what} must be {n} finite numbers, got {values!r}")
    return array


def _check_position(values) -> np.ndarray:
    p = _finite(values, 3, "position")
    for v, (low, high), axis in zip(p, WORKSPACE, "xyz"):
        if not low <= v <= high:
            raise InvalidInputError(f"position {axis} must be between {low} and {high} m, got {v!r}")
    return p


def _choice(value, options, what: str):
    if not isinstance(value, str) or value not in options:
        raise InvalidInputError(f"{what} must be one of {sorted(options)}, got {value!r}")
    return value


def _frame_towards(normal) -> np.ndarray:
    """A rotation matrix whose z column is ``normal`` (unit)."""
    z = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    helper = np.array([0.0, 0.0, 1.0]) if abs(z[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def _guarded(what: str):
    """Run a client callback; a bad value or a failure is logged and ignored, never raised into the server."""
    def wrap(callback):
        @functools.wraps(callback)
        def run(*args, **kwargs):
            try:
                return callback(*args, **kwargs)
            except Exception as exc:
                log.warning("ignored a %s message from a client: %s", what, exc)
        return run
    return wrap


class LiveViewer:
    """The live viewer's server.

    Parameters
    ----------
    character : Character, optional
    host : str
        Address to bind; loopback by default (only this machine can connect).
    port : int
        Port (0: any free one, see :attr:`port`); viser takes the next free one if it is taken.
    gesture_dirs : sequence of path-like
        Folders whose gesture files get a button.
    out_dir : path-like
        Where recordings are written (a sub-folder each).
    fps : float
        Frames sent to the browsers per second (at most).
    allowed_origins : sequence of str
        Origins answered besides the viewer's own (:class:`~asmm.live.origins.OriginPolicy`): by default
        a request whose ``Host`` or ``Origin`` is not the viewer's gets 403, and a client may change only
        the values of the controls (:func:`~asmm.live.origins.user_updates_only`).

    Notes
    -----
    The page is served at once, showing the rest pose; the controllers start
    with :meth:`start_controllers` (once the arm maps are learned or loaded,
    which the page says meanwhile).  :meth:`close` stops everything.
    """

    def __init__(self, character: Character | None = None, *, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT,
                 gesture_dirs=(), out_dir=DEFAULT_OUT_DIR, fps: float = 30.0, allowed_origins=()):
        if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
            raise InvalidInputError(f"port must be an integer from 0 to 65535, got {port!r}")
        viser = _viser()
        check_host(host)
        self._so3 = viser.transforms.SO3
        self.character = Character() if character is None else character
        self.gestures = gesture_files(gesture_dirs)
        self.out_dir = check_output_folder(out_dir, "out_dir")
        self.fps = float(check_positive(fps, "fps"))
        self.clock: WallClock | None = None
        self.expressivity = Expressivity()
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._frames_sent = collections.deque(maxlen=100)
        self._last_palm = {}
        self._quiet = set()  # choosers being set from here, whose update is not an action
        #: Who the server answers.
        self.policy = OriginPolicy(host, allowed_origins)
        self._one_line = OneLineErrors()
        logging.getLogger("websockets.server").addFilter(self._one_line)
        with guarded_serving(self.policy):
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.host = host
        try:
            user_updates_only(self.server)
            self._build_scene()
            self._build_gui()
        except BaseException:
            self.server.stop()
            raise
        self._pusher = threading.Thread(target=self._push_frames, name="asmm-live-frames", daemon=True)
        self._pusher.start()

    # ------------------------------------------------------------------ addresses
    @property
    def port(self) -> int:
        """The port bound."""
        return self.server.get_port()

    @property
    def url(self) -> str:
        """The page's address."""
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/"

    # ------------------------------------------------------------------ scene
    def _build_scene(self) -> None:
        scene = self.server.scene
        scene.set_up_direction("+z")
        h = self.character.height
        camera = self.server.initial_camera  # in front, a little to the right, the whole figure in view
        camera.position = (0.85 * h, 1.7 * h, 0.75 * h)
        camera.look_at = (0.0, 0.0, 0.56 * h)
        camera.fov = np.radians(40.0)
        scene.add_grid("/floor", width=3.0, height=3.0, cell_size=0.25, section_size=1.0, plane_color=(230, 229, 224),
                       plane_opacity=1.0, shadow_opacity=0.2)
        for mesh in body_meshes(h):
            scene.add_mesh_simple(f"/body/{mesh.name.replace(' ', '_')}", mesh.vertices, mesh.faces,
                                  color=mesh.colour, cast_shadow=False)
        self._limbs = LimbMeshes(self.character)
        rest = self.character.rest_bone_frames()
        self._limb_handles = {
            colour: scene.add_mesh_simple(f"/limbs/{colour}", vertices, self._limbs.faces[colour],
                                          color=colour_u8(colour), cast_shadow=False)
            for colour, vertices in self._limbs.vertices(rest).items()}
        self._gizmos, self._marks, self._trails, self._palms = {}, {}, {}, {}
        trail = max(2, int(TRAIL_SECONDS * self.fps))
        self._trail_points = {side: collections.deque(maxlen=trail) for side in SIDES}
        s = h / REFERENCE_HEIGHT
        for side in SIDES:
            colour = colour_u8(side)
            wrist = rest[f"{side}_wrist"]
            palm = wrist[:3, :3] @ np.array(PALM_NORMALS[side])
            self._last_palm[side] = palm
            gizmo = scene.add_transform_controls(f"/gizmo/{side}", scale=0.16 * s, line_width=2.0,
                                                 position=wrist[:3, 3] + np.array([0.0, 0.12 * s, 0.0]),
                                                 wxyz=self._so3.from_matrix(_frame_towards(palm)).wxyz)
            scene.add_line_segments(f"/gizmo/{side}/palm", np.array([[[0.0, 0.0, 0.0], [0.0, 0.0, 0.09 * s]]]),
                                    colour, thickness=4.0, thickness_units="screen")
            gizmo.on_update(_guarded("gizmo")(functools.partial(self._on_gizmo, side)))
            self._gizmos[side] = gizmo
            self._marks[side] = scene.add_icosphere(f"/targets/{side}", radius=0.036 * s, color=colour, opacity=0.45,
                                                    cast_shadow=False, visible=False)
            self._trails[side] = scene.add_line_segments(f"/trails/{side}", np.zeros((1, 2, 3)), colour,
                                                         thickness=3.0, thickness_units="screen", visible=False)
            self._palms[side] = scene.add_line_segments(f"/palms/{side}", np.zeros((1, 2, 3)), colour,
                                                        thickness=3.0, thickness_units="screen")

    # ------------------------------------------------------------------ GUI
    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.configure_theme(control_width="medium")
        self._status = gui.add_markdown("**Loading the arm maps** (learned on the first run only)...")
        self._numbers = gui.add_markdown("")
        self._choosers = {}
        for side in SIDES:
            with gui.add_folder(f"{side.capitalize()} hand"):
                place = gui.add_dropdown("Place", ["(gizmo)", *place_names()], initial_value="(gizmo)")
                palm = gui.add_dropdown("Palm", ["(gizmo)", *PALM_ORIENTATIONS], initial_value="(gizmo)")
                shape = gui.add_dropdown("Shape", list(HAND_SHAPES), initial_value="relaxed")
                place.on_update(self._chooser("place", functools.partial(self.choose_place, side), "(gizmo)"))
                palm.on_update(self._chooser("palm", functools.partial(self.choose_palm, side), "(gizmo)"))
                shape.on_update(self._chooser("shape", functools.partial(self.choose_shape, side), "relaxed"))
                self._choosers[side] = (place, palm, shape)
        with gui.add_folder("Expressivity"):
            self._sliders = {
                "speed": gui.add_slider("Speed", 0.3, 3.0, 0.05, 1.0),
                "tension": gui.add_slider("Tension", 0.0, 1.0, 0.05, 0.5),
                "fluidity": gui.add_slider("Fluidity", 0.0, 1.0, 0.05, 0.5),
            }
            for slider in self._sliders.values():
                slider.on_update(_guarded("expressivity")(lambda event: self._from_page(event.target) and
                                                          self.set_expressivity(**{name: s.value for name, s
                                                                                   in self._sliders.items()})))
        with gui.add_folder("Gestures"):
            if not self.gestures:
                gui.add_markdown("No gesture files (see `--gestures DIR`).")
            for label in self.gestures:
                button = gui.add_button(label)
                button.on_click(_guarded("gesture")(lambda event, label=label: self.play(label)))
            stop = gui.add_button("Stop playing")
            stop.on_click(_guarded("stop")(lambda event: self.clock and self.clock.stop_playing()))
        self._record = gui.add_button("Record", color="red")
        self._record.on_click(_guarded("record")(lambda event: self.toggle_recording()))
        self._saved = gui.add_markdown("")

    # ------------------------------------------------------------------ controllers
    def start_controllers(self, maps: dict | None = None) -> None:
        """Start the controllers (a wall clock at 50 Hz), the arms driven by ``maps`` (GSMM without)."""
        with self._lock:
            if self.clock is not None:
                return
            self.clock = WallClock(Scheduler(self.character, maps)).start()
            kinds = ", ".join(f"{side} {'ASMM' if maps and maps.get(side) is not None else 'GSMM'}" for side in SIDES)
            self._status.content = (f"**Live** ({kinds}): drag a gizmo, choose a place or a shape, play a gesture. "
                                    "The blue axis of a gizmo is the palm's direction.")

    def _show(self, handle, value) -> None:
        """Show ``value`` in a chooser without acting on it (an action from the Python API)."""
        if handle.value != value:
            self._quiet.add(id(handle))
            try:
                handle.value = value
            finally:
                self._quiet.discard(id(handle))

    def _chooser(self, what: str, action, initial: str):
        """The callback of a chooser: ``action(value)``; a refused value is logged and the last good one shown again."""
        shown = {}

        def callback(event):
            handle = event.target
            if not self._from_page(handle):
                return
            try:
                action(handle.value)
                shown[id(handle)] = handle.value
            except Exception as exc:
                log.warning("ignored a %s message from a client: %s", what, exc)
                self._show(handle, shown.get(id(handle), initial))
        return callback

    def _from_page(self, handle) -> bool:
        return id(handle) not in self._quiet

    def _need_clock(self) -> WallClock:
        if self.clock is None:
            raise InvalidInputError("the controllers are not started yet (the arm maps are loading)")
        return self.clock

    # ------------------------------------------------------------------ actions (the page and the Python API)
    def move_target(self, side: str, position, palm=None) -> None:
        """Move the wrist target of ``side`` to ``position`` [m] (tracked, as a gizmo drag), and the palm's if given.

        The gizmo of that hand follows.
        """
        side = _choice(side, SIDES, "side")
        position = _check_position(position)
        clock = self._need_clock()
        clock.track(side, position, self.expressivity)
        gizmo = self._gizmos[side]
        gizmo.position = position
        if palm is not None:
            normal = _finite(palm, 3, "palm")
            if np.linalg.norm(normal) < 1e-9:
                raise InvalidInputError("palm must be a non-zero vector")
            self._give_palm(side, normal / np.linalg.norm(normal))
            gizmo.wxyz = self._so3.from_matrix(_frame_towards(normal)).wxyz

    def _on_gizmo(self, side: str, event) -> None:
        gizmo = event.target
        position = _check_position(gizmo.position)
        wxyz = _finite(gizmo.wxyz, 4, "orientation")
        if np.linalg.norm(wxyz) < 1e-6:
            raise InvalidInputError("orientation must be a non-zero quaternion")
        self._need_clock().track(side, position, self.expressivity)
        normal = self._so3(wxyz / np.linalg.norm(wxyz)).as_matrix()[:, 2]
        turned = np.arccos(np.clip(normal @ self._last_palm[side], -1.0, 1.0))
        if turned > _PALM_STEP or (getattr(event, "phase", "") == "end" and turned > np.radians(0.5)):
            self._give_palm(side, normal)

    def _give_palm(self, side: str, normal) -> None:
        self._last_palm[side] = np.asarray(normal, dtype=float)
        self._need_clock().give(HandTarget(side, palm=normal, label="palm"), self.expressivity)

    def choose_place(self, side: str, place: str) -> None:
        """Send the wrist of ``side`` to a named place (a new target, not a tracked one); the gizmo goes there."""
        side = _choice(side, SIDES, "side")
        if place == "(gizmo)":
            return
        place = _choice(place, place_names(), "place")
        position = place_position(self.character, place)
        self._need_clock().give(HandTarget(side, position=position, label=place), self.expressivity)
        self._gizmos[side].position = position
        self._show(self._choosers[side][0], place)

    def choose_palm(self, side: str, name: str) -> None:
        """Turn the palm of ``side`` to a named orientation (see :data:`~asmm.gestures.targets.PALM_ORIENTATIONS`)."""
        side = _choice(side, SIDES, "side")
        if name == "(gizmo)":
            return
        normal = palm_direction(_choice(name, PALM_ORIENTATIONS, "palm"), side)
        self._give_palm(side, normal)
        self._gizmos[side].wxyz = self._so3.from_matrix(_frame_towards(normal)).wxyz
        self._show(self._choosers[side][1], name)

    def choose_shape(self, side: str, name: str) -> None:
        """Give the hand of ``side`` a named shape (see :data:`~asmm.gestures.targets.HAND_SHAPES`)."""
        side = _choice(side, SIDES, "side")
        shape = hand_shape(_choice(name, HAND_SHAPES, "shape"))
        self._need_clock().give(HandTarget(side, shape=shape, label=name), self.expressivity)
        self._show(self._choosers[side][2], name)

    def set_expressivity(self, speed: float = 1.0, tension: float = 0.5, fluidity: float = 0.5) -> None:
        """The expressivity of what is given from now on (the gesture files keep their own)."""
        speed, tension, fluidity = _finite([speed, tension, fluidity], 3, "expressivity")
        self.expressivity = Expressivity(float(np.clip(speed, 0.3, 3.0)), float(np.clip(tension, 0.0, 1.0)),
                                         float(np.clip(fluidity, 0.0, 1.0)))
        for name, slider in self._sliders.items():
            self._show(slider, getattr(self.expressivity, name))

    def play(self, label: str) -> None:
        """Play the gesture file with this button label (one of :attr:`gestures`)."""
        _, program = self.gestures[_choice(label, self.gestures, "gesture")]
        self._need_clock().play(program)

    def toggle_recording(self):
        """Start recording, or stop and write the files (returns their paths then, None when starting)."""
        clock = self._need_clock()
        if clock.snapshot().recording or self._record.label != "Record":
            return self.stop_recording()
        self.start_recording()
        return None

    def start_recording(self) -> None:
        """Record what is played from now on."""
        self._need_clock().start_recording()
        self._record.label = "Stop and save"
        self._saved.content = "Recording..."

    def stop_recording(self) -> dict:
        """Stop recording and write BVH, MP4 and a gesture file; returns their paths (see :mod:`asmm.live.recording`)."""
        from .recording import save_recording

        recording = self._need_clock().stop_recording()
        self._record.label = "Record"
        self._saved.content = "Writing the files..."
        stamp = time.strftime("recording-%Y%m%d-%H%M%S")
        folder = next(self.out_dir / name for name in (stamp, *(f"{stamp}-{n}" for n in range(2, 10_000)))
                      if not (self.out_dir / name).exists())  # a second recording within a second has its own
        files = save_recording(recording, folder)
        self._saved.content = f"Saved to `{folder}`: " + ", ".join(f"`{p.name}`" for p in files.values())
        log.info("recording saved to %s", folder)
        return files

    def snapshot(self):
        """The wall clock's last :class:`~asmm.gestures.wall_clock.Snapshot` (None before the controllers start)."""
        return None if self.clock is None else self.clock.snapshot()

    @property
    def frames_per_second(self) -> float:
        """Frames sent to the browsers per second, over the last 100."""
        sent = self._frames_sent
        return (len(sent) - 1) / (sent[-1] - sent[0]) if len(sent) > 1 and sent[-1] > sent[0] else float("nan")

    # ------------------------------------------------------------------ frames
    def _push_frames(self) -> None:
        last_time = None
        last_numbers = 0.0
        period = 1.0 / self.fps
        next_frame = time.perf_counter()
        while not self._stop.wait(max(0.0, next_frame - time.perf_counter())):
            next_frame = max(next_frame + period, time.perf_counter() - period)
            snap = self.snapshot()
            if snap is None or snap.time == last_time:
                continue
            last_time = snap.time
            try:
                self._send_frame(snap)
            except Exception as exc:  # a closing server, a vanished client: the next frame tries again
                log.debug("frame not sent: %s", exc)
                continue
            self._frames_sent.append(time.perf_counter())
            if time.perf_counter() - last_numbers > 0.5:
                last_numbers = time.perf_counter()
                self._numbers.content = self._numbers_text(snap)

    def _send_frame(self, snap) -> None:
        frames = {name: f[0] for name, f in self.character.bone_frames({n: q[None] for n, q in snap.q.items()}).items()}
        vertices = self._limbs.vertices(frames)
        with self.server.atomic():
            for colour, v in vertices.items():
                self._limb_handles[colour].vertices = v
            for side in SIDES:
                wrist = frames[f"{side}_wrist"]
                target = snap.targets[side]
                mark = self._marks[side]
                if target is not None:
                    mark.position = target
                mark.visible = target is not None
                trail = self._trail_points[side]
                trail.append(wrist[:3, 3].copy())
                if len(trail) > 1:
                    points = np.array(trail)
                    self._trails[side].points = np.stack([points[:-1], points[1:]], axis=1)
                    self._trails[side].visible = True
                normal = wrist[:3, :3] @ np.array(PALM_NORMALS[side])
                centre = 0.5 * (wrist[:3, 3] + frames[f"{side}_middle1"][:3, 3])
                self._palms[side].points = np.array([[centre, centre + 0.07 * normal]])

    @staticmethod
    def _numbers_text(snap) -> str:
        def metres(d):
            return "no target" if not np.isfinite(d) else f"{100 * d:.1f} cm"

        lines = [
            f"control **{snap.rate_hz:.1f} Hz**, step {snap.step_ms:.1f} ms (p99 {snap.step_p99_ms:.1f} ms)",
            f"wrist to target: right {metres(snap.distance['right'])}, left {metres(snap.distance['left'])}",
        ]
        if snap.playing:
            lines.append(f"playing: {snap.playing}")
        if snap.recording:
            lines.append("**recording**")
        return "  \n".join(lines)

    # ------------------------------------------------------------------ end
    def close(self) -> None:
        """Stop the controllers, the frames and the server."""
        self._stop.set()
        self._pusher.join(timeout=2.0)
        if self.clock is not None:
            self.clock.close()
        self.server.stop()
        logging.getLogger("websockets.server").removeFilter(self._one_line)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

