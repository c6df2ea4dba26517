"""The views of the video: framing, symmetry, depth order against the body, palm colour."""

import numpy as np
import pytest

import asmm.render.limbs as limbs
from asmm.character.body import Character
from asmm.character.hand import PALM_NORMALS
from asmm.character.volumes import body_ellipsoids
from asmm.errors import InvalidInputError
from asmm.motion import Motion
from asmm.render import render_frame, write_video
from asmm.render.camera import FRAME_MARGINS, VIEWS, view_camera
from asmm.render.text import caption_rows
from asmm.render.video import _Player

CHARACTER = Character()
#: The right hand in front of the chest (wrist about 8 cm in front of it).
HAND_ON_CHEST = [0.6, 0.0, 1.2, 2.0, 0.0, 0.0, 0.0]
#: The right hand behind the back.
HAND_BEHIND = [-0.9, 0.2, 1.0, 1.6, 0.0, 0.0, 0.0]
#: The elbow behind the chest, the forearm coming out in front of it towards the wrist.
FOREARM_THROUGH = [-0.24, -0.36, 0.24, 2.48, 1.25, 0.54, -0.26]


def _motion(**arms):
    q = {n: np.zeros((1, ch.n_dof)) for n, ch in CHARACTER.chains.items()}
    for name, angles in arms.items():
        q[name] = np.asarray(angles, dtype=float)[None]
    return Motion(CHARACTER, [0.0], q)


def _frames(motion):
    return {k: v[0] for k, v in CHARACTER.bone_frames(motion.q).items()}


def _surface_points(n=200):
    rng = np.random.default_rng(0)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.concatenate([e.centre + d * e.radii for e in body_ellipsoids(CHARACTER.height)])


@pytest.mark.parametrize("view", list(VIEWS))
@pytest.mark.parametrize("size", [(640, 480), (720, 960)])
def test_every_view_frames_the_whole_figure_with_a_margin(view, size):
    w, h = size
    rows = caption_rows(size)
    cam = view_camera(CHARACTER, view, size, bottom_rows=rows)
    xy, _ = cam.project(_surface_points())
    m = FRAME_MARGINS
    assert xy[:, 0].min() >= m["side"] * w - 1 and xy[:, 0].max() <= (1 - m["side"]) * w + 1
    assert xy[:, 1].min() >= m["top"] * h - 1
    assert xy[:, 1].max() <= h - rows - m["bottom"] * h + 1  # the feet stay above the caption
    # framed tightly: the figure fills the height (or the width) between the margins
    filled = max((xy[:, 1].max() - xy[:, 1].min()) / (h - rows - (m["top"] + m["bottom"]) * h),
                 (xy[:, 0].max() - xy[:, 0].min()) / ((1 - 2 * m["side"]) * w))
    assert filled > 0.97


def test_points_of_the_motion_widen_the_framing():
    hand_up = [[0.2, 0.3, 2.3]]
    cam = view_camera(CHARACTER, "front", (640, 480), hand_up)
    xy, _ = cam.project(hand_up)
    assert 0.0 < xy[0, 1] < 0.1 * 480  # in the picture, near the top margin
    assert np.linalg.norm(cam.position - cam.target) > np.linalg.norm(
        view_camera(CHARACTER, "front", (640, 480)).position - cam.target) - 1e-9


def test_the_front_view_is_centred_so_a_mirrored_pose_looks_mirrored():
    pose = [0.9, 0.7, 0.0, 1.0, 0.3, 0.2, 0.0]
    frames = _frames(_motion(right_arm=pose, left_arm=pose))
    cam = view_camera(CHARACTER, "front", (640, 480))
    for bone in ("wrist", "elbow", "middle3", "thumb2"):
        (right, left), _ = cam.project(np.array([frames[f"right_{bone}"][:3, 3], frames[f"left_{bone}"][:3, 3]]))
        assert right[0] + left[0] == pytest.approx(640.0, abs=1e-6)  # mirrored about the image's centre line
        assert right[1] == pytest.approx(left[1], abs=1e-6)
        assert right[0] < 320.0  # the character's right hand on the left of the picture: it faces us


def test_views_differ_and_a_bad_view_is_refused(tmp_path):
    m = _motion()
    pictures = {v: render_frame(m, 0.0, size=(96, 72), view=v) for v in VIEWS}
    assert all(p.shape == (72, 96, 3) for p in pictures.values())
    assert not np.array_equal(pictures["front"], pictures["side"])
    assert not np.array_equal(pictures["front"], pictures["top"])
    for call in (lambda: render_frame(m, 0.0, view="back"),
                 lambda: write_video(m, tmp_path / "m.mp4", view=3)):
        with pytest.raises(InvalidInputError, match=r"view must be one of front, three-quarter, side, top, got"):
            call()
    assert list(tmp_path.iterdir()) == []


def _pixel(image, cam, point):
    xy, _ = cam.project(np.asarray(point)[None])
    x, y = xy[0].astype(int)
    return image[y - 1:y + 2, x - 1:x + 2].reshape(-1, 3).mean(axis=0)


def _is_skin(rgb):
    return rgb[0] > rgb[2] + 40  # skin and palm are red-orange; shirt, trousers and hair are not


@pytest.mark.parametrize("view", ["front", "three-quarter"])
def test_a_hand_in_front_of_the_chest_is_drawn_in_front_and_one_behind_the_back_is_hidden(view):
    size = (360, 480)
    for pose, in_front in ((HAND_ON_CHEST, True), (HAND_BEHIND, False)):
        m = _motion(right_arm=pose)
        image = render_frame(m, 0.0, size=size, view=view)
        cam = _Player(m, size, view).renderer.camera  # the camera of the picture
        frames = _frames(m)
        palm = 0.5 * (frames["right_wrist"][:3, 3] + frames["right_middle1"][:3, 3])
        assert _is_skin(_pixel(image, cam, palm)) == in_front, (view, pose)


def test_the_part_of_a_limb_in_front_of_the_body_is_drawn_even_if_the_rest_is_behind(monkeypatch):
    """The elbow behind the chest, the wrist in front: the forearm near the wrist is seen, near the elbow not."""
    size = (360, 480)
    m = _motion(right_arm=FOREARM_THROUGH)
    colours = dict(limbs.COLOURS, shirt=(1.0, 0.0, 0.0))  # the sleeves red, the body as drawn
    monkeypatch.setattr(limbs, "COLOURS", colours)
    player = _Player(m, size, "front")
    cam, static = player.renderer.camera, player.renderer.static
    image = next(player.render(np.array([0.0])))
    frames = _frames(m)
    elbow, wrist = frames["right_elbow"][:3, 3], frames["right_wrist"][:3, 3]
    seen = 0
    for t, expect_red in ((0.15, False), (0.8, True)):
        point = elbow + t * (wrist - elbow)
        ((x, y),), depth = cam.project(point[None])
        body = static.body_depth[int(y), int(x)]
        assert np.isfinite(body) and (depth[0] < body) == expect_red  # the pose is as described
        rgb = _pixel(image, cam, point)
        red = rgb[0] > 50 and max(rgb[1], rgb[2]) < 0.3 * rgb[0]  # a sleeve, not the blue chest
        assert red == expect_red, (t, rgb)
        seen += red
    assert seen == 1


def test_arm_capsules_are_cut_into_pieces_joined_without_a_gap():
    assert limbs.ARM_PIECES >= 2
    painter = limbs.LimbPainter(CHARACTER, view_camera(CHARACTER), 1.0)
    frames = CHARACTER.rest_bone_frames()
    items = painter.items(frames, painter.positions(frames))
    samples = np.concatenate(items.samples)
    shoulder, elbow = frames["right_shoulder"][:3, 3], frames["right_elbow"][:3, 3]
    on_upper_arm = [s for s in samples if np.allclose(np.cross(s[2] - s[0], elbow - shoulder), 0.0, atol=1e-9)
                    and np.linalg.norm(s[1] - shoulder) < np.linalg.norm(elbow - shoulder)
                    and np.dot(s[1] - shoulder, elbow - shoulder) > 0]
    mids = sorted({round(float(np.linalg.norm(s[1] - shoulder)), 6) for s in on_upper_arm})
    assert len(mids) == limbs.ARM_PIECES  # one set of samples per piece (each shared by its bands)


def test_capsule_pieces_are_projected_once_and_sorted_at_the_whole_capsules_depth(monkeypatch):
    cam = view_camera(CHARACTER, "three-quarter", (360, 480))
    painter = limbs.LimbPainter(CHARACTER, cam, 1.0)
    a3, b3 = np.array([[0.3, 0.2, 1.4], [0.0, 0.0, 1.0]]), np.array([[0.1, -0.3, 0.9], [0.0, 0.1, 1.3]])
    radii, base, pieces = np.array([0.05, 0.04]), np.array([[0.8, 0.2, 0.2], [0.2, 0.2, 0.8]]), np.array([3, 1])
    whole = 0.5 * (cam.project(a3)[1] + cam.project(b3)[1])
    calls = []
    project = type(cam).project
    monkeypatch.setattr(type(cam), "project", lambda self, points: calls.append(np.shape(points)) or project(self, points))
    items = limbs.Items()
    painter._add_capsules(items, a3, b3, radii, radii, base, pieces=pieces)
    assert calls == [(2, 4, 3)]  # the ends of the four pieces, in one call
    depth = np.concatenate(items.depth).reshape(len(limbs.BANDS), 4)
    np.testing.assert_allclose(depth, np.tile(np.repeat(whole, pieces), (len(limbs.BANDS), 1)), rtol=1e-15)
    centre = np.concatenate(items.samples)[:4, 1]  # the middle sample of each piece, outermost band
    np.testing.assert_allclose(centre[:3], a3[0] + np.array([[1 / 6], [3 / 6], [5 / 6]]) * (b3[0] - a3[0]))


def test_the_palm_is_coloured_apart_from_the_back_of_the_hand():
    """The forearm turned a quarter either way: the palm faces the camera for one sign, the back of the hand for the other."""
    size = (360, 480)
    ratios = {}
    for pronation in (1.3, -1.3):
        m = _motion(right_arm=[0.0, 0.0, 0.0, 0.0, pronation, 0.0, 0.0])
        player = _Player(m, size, "front")
        cam = player.renderer.camera
        image = next(player.render(np.array([0.0]))).astype(float)
        frames = _frames(m)
        rot = frames["right_wrist"][:3, :3]
        centre = 0.5 * (frames["right_wrist"][:3, 3] + frames["right_middle1"][:3, 3])
        facing = float((rot @ np.array(PALM_NORMALS["right"])) @ (cam.position - centre))
        rgb = _pixel(image, cam, centre)
        assert rgb[0] > rgb[2] + 20  # a hand, not the shirt
        ratios["palm" if facing > 0 else "back"] = rgb[2] / rgb[0]
    assert ratios["palm"] > ratios["back"] + 0.06  # the palm is paler and pinker: more blue for its red
