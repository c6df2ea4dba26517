import numpy as np
import pytest
from scipy.spatial import cKDTree

from asmm.character.body import Character
from asmm.character.volumes import (
    LIMB_CAPSULES,
    OBSTACLE_PARTS,
    REFERENCE_HEIGHT,
    Ellipsoid,
    body_ellipsoids,
    ellipsoid_gap,
    limb_capsules,
    limb_intrusions,
    segment_gap,
)

#: Right arm across the body: shoulder flexion 0, abduction -5 (adduction), internal rotation 70, elbow 100 [deg].
ACROSS_DEG = (0.0, -5.0, 70.0, 100.0, 0.0, 0.0, 0.0)


def _bone_frames(character, right_arm_deg=None):
    """Bone frames (T = 1) of the rest pose, with the right arm at ``right_arm_deg`` if given."""
    q = {name: np.zeros((1, chain.n_dof)) for name, chain in character.chains.items()}
    if right_arm_deg is not None:
        q["right_arm"] = np.radians(np.asarray(right_arm_deg, dtype=float))[None]
    return character.bone_frames(q)


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@pytest.fixture(scope="module")
def chest():
    (e,) = body_ellipsoids(parts=("chest",))
    return e


# ---------------------------------------------------------------------- body ellipsoids
@pytest.mark.parametrize("height", [1.5, 1.92])
def test_body_ellipsoids_scale_with_the_height(height):
    ref = body_ellipsoids(REFERENCE_HEIGHT)
    scaled = body_ellipsoids(height)
    assert [e.name for e in scaled] == [e.name for e in ref]
    assert [e.material for e in scaled] == [e.material for e in ref]
    k = height / REFERENCE_HEIGHT
    for a, b in zip(scaled, ref):
        np.testing.assert_allclose(a.centre, b.centre * k, rtol=1e-12, atol=1e-15, err_msg=a.name)
        np.testing.assert_allclose(a.radii, b.radii * k, rtol=1e-12, atol=1e-15, err_msg=a.name)


def test_body_ellipsoids_keep_the_named_parts_in_table_order():
    assert [e.name for e in body_ellipsoids(parts=("chest", "head"))] == ["head", "chest"]
    assert [e.name for e in body_ellipsoids(parts=OBSTACLE_PARTS)] == list(OBSTACLE_PARTS)
    assert len(body_ellipsoids()) == 18


def test_limb_capsules_name_the_bones_of_their_side():
    upper, forearm, hand = limb_capsules("left")
    assert (upper.start, upper.end, forearm.end, hand.end) == ("left_shoulder", "left_elbow", "left_wrist",
                                                               "left_middle1")
    assert (upper.start_radius, upper.end_radius, forearm.start_radius, forearm.end_radius) == (0.047, 0.037,
                                                                                                0.036, 0.027)
    assert len(LIMB_CAPSULES) == 6
    bones = {b.name for b in Character().bones}
    assert {c.start for c in LIMB_CAPSULES} | {c.end for c in LIMB_CAPSULES} <= bones


# ---------------------------------------------------------------------- ellipsoid_gap
def test_gap_of_a_sphere_is_exact():
    centre, r = np.array([0.1, -0.2, 1.3]), 0.12
    ball = Ellipsoid("ball", centre, np.full(3, r), "skin")
    rng = np.random.default_rng(0)
    points = centre + np.concatenate([rng.uniform(-0.5, 0.5, (180, 3)), rng.uniform(-0.06, 0.06, (20, 3))])
    gap, normal = ellipsoid_gap(points, [ball])
    assert gap.shape == (200, 1) and normal.shape == (200, 1, 3)
    np.testing.assert_allclose(gap[:, 0], np.linalg.norm(points - centre, axis=1) - r, atol=1e-12)
    np.testing.assert_allclose(normal[:, 0], _unit(points - centre), atol=1e-12)
    inside = np.linalg.norm(points - centre, axis=1) < r
    assert inside.sum() >= 20 and np.all(gap[inside, 0] < 0) and np.all(gap[~inside, 0] > 0)


def test_gap_is_negative_inside_the_body():
    ellipsoids = body_ellipsoids()
    gap, _ = ellipsoid_gap([e.centre for e in ellipsoids], ellipsoids)
    assert np.all(np.diag(gap) < 0)  # each centre is inside its own ellipsoid
    np.testing.assert_allclose(np.diag(gap), [-e.radii.min() for e in ellipsoids])


def test_gap_is_within_a_few_mm_of_the_true_distance_near_the_chest(chest):
    # the surface, densely sampled (about 0.6 mm apart)
    u, v = np.meshgrid(np.linspace(0.0, np.pi, 700), np.linspace(0.0, 2 * np.pi, 1400, endpoint=False),
                       indexing="ij")
    sphere = np.stack([np.sin(u) * np.cos(v), np.sin(u) * np.sin(v), np.cos(u)], axis=-1).reshape(-1, 3)
    tree = cKDTree(chest.centre + chest.radii * sphere)
    # points up to 3 cm inside and outside, along the surface normal of random surface points
    rng = np.random.default_rng(1)
    on = chest.centre + chest.radii * _unit(rng.normal(size=(2000, 3)))
    n = _unit((on - chest.centre) / chest.radii ** 2)
    points = on + rng.uniform(-0.03, 0.03, 2000)[:, None] * n
    dist, _ = tree.query(points)
    inside = np.linalg.norm((points - chest.centre) / chest.radii, axis=1) < 1.0
    true = np.where(inside, -dist, dist)
    gap = ellipsoid_gap(points, [chest])[0][:, 0]
    assert inside.sum() > 500 and (~inside).sum() > 500
    assert np.all(np.sign(gap) == np.where(inside, -1.0, 1.0))
    assert np.abs(gap - true).max() < 0.003
    # outside, the first-order gap never overstates the clearance
    assert np.all(gap[~inside] <= true[~inside] + 1e-9)


def test_gap_normal_points_outward(chest):
    ellipsoids = body_ellipsoids(parts=OBSTACLE_PARTS)
    rng = np.random.default_rng(2)
    points = chest.centre + rng.uniform(-1.0, 1.0, (500, 3)) * (chest.radii + 0.03)
    gap, normal = ellipsoid_gap(points, ellipsoids)
    np.testing.assert_allclose(np.linalg.norm(normal, axis=-1), 1.0, atol=1e-12)
    moved, _ = ellipsoid_gap(points[:, None, :] + 1e-3 * normal, ellipsoids)  # (500, m, m)
    stepped = np.einsum("nkk->nk", moved)  # each point moved along the normal of each ellipsoid
    assert np.all(stepped > gap)
    # and away from the centre
    k = [e.name for e in ellipsoids].index("chest")
    assert np.all(np.einsum("ni,ni->n", normal[:, k], points - chest.centre) > 0)


# ---------------------------------------------------------------------- segment_gap
def test_segment_gap_of_a_capsule_crossing_the_chest_is_negative(chest):
    across = chest.centre + np.array([[-0.4, 0.0, 0.0], [0.4, 0.0, 0.0]])
    gap = segment_gap(across[0], across[1], 0.03, 0.02, [chest])
    assert gap.shape == () and gap < -0.1
    # batched: one crossing, one grazing from outside
    starts = np.stack([across[0], chest.centre + [0.0, chest.radii[1] + 0.05, -0.3]])
    ends = np.stack([across[1], chest.centre + [0.0, chest.radii[1] + 0.05, 0.3]])
    gaps = segment_gap(starts, ends, 0.03, 0.02, [chest])
    assert gaps.shape == (2,) and gaps[0] < 0 < gaps[1]


def test_segment_gap_far_away_is_the_distance_minus_the_radius(chest):
    centre, r = np.array([0.0, 3.0, 1.0]), 0.1  # 3 m in front of the body
    ball = Ellipsoid("ball", centre, np.full(3, r), "skin")
    start, end = centre + [1.0, -0.5, 0.0], centre + [1.0, 0.5, 0.0]  # nearest at the middle, 1 m away
    assert segment_gap(start, end, 0.02, 0.02, [ball]) == pytest.approx(1.0 - r - 0.02, abs=1e-12)
    # along an axis of the chest, pointing away from it: the nearest end, with its own radius
    x = chest.centre + [chest.radii[0], 0.0, 0.0]
    gap = segment_gap(x + [0.5, 0.0, 0.0], x + [0.8, 0.0, 0.0], 0.04, 0.01, [chest])
    assert gap == pytest.approx(0.5 - 0.04, abs=1e-12)
    # the nearest of several ellipsoids counts
    assert segment_gap(start, end, 0.02, 0.02, [chest, ball]) == pytest.approx(1.0 - r - 0.02, abs=1e-12)


# ---------------------------------------------------------------------- limb_intrusions
def test_arms_at_rest_are_clear_of_the_body():
    for height in (REFERENCE_HEIGHT, 1.55):
        c = Character(height)
        depth = limb_intrusions(c, _bone_frames(c))
        assert sorted(depth) == sorted(limb.name for limb in LIMB_CAPSULES if not limb.name.endswith("hand"))
        for name, d in depth.items():
            assert d.shape == (1,) and d[0] < -0.01, (height, name, d)


def test_forearm_pushed_across_the_chest_is_inside():
    c = Character()
    frames = _bone_frames(c, ACROSS_DEG)
    shoulder, elbow, wrist = (frames[f"right_{b}"][0, :3, 3] for b in ("shoulder", "elbow", "wrist"))
    (chest,) = body_ellipsoids(c.height, ("chest",))
    # the pose is what it says: elbow at the right side, wrist past the midline, inside the front of the chest
    assert elbow[0] > 0.15 and abs(elbow[1]) < 0.05 and elbow[2] < shoulder[2] - 0.25
    assert wrist[0] < -0.02 and wrist[1] < chest.centre[1] + chest.radii[1]
    assert chest.centre[2] - chest.radii[2] < wrist[2] < chest.centre[2]
    depth = limb_intrusions(c, frames)
    assert depth["right forearm"][0] > 0.03
    assert depth["right upper arm"][0] < 0  # only the forearm goes in
    assert depth["left upper arm"][0] < 0 and depth["left forearm"][0] < 0


def test_limb_intrusions_go_frame_by_frame():
    c = Character()
    rest, across = _bone_frames(c), _bone_frames(c, ACROSS_DEG)
    frames = {name: np.concatenate([rest[name], across[name], rest[name]]) for name in rest}
    depth = limb_intrusions(c, frames)
    assert depth["right forearm"].shape == (3,)
    assert depth["right forearm"][0] < 0 < depth["right forearm"][1] and depth["right forearm"][2] < 0
    np.testing.assert_array_equal(depth["left forearm"], np.repeat(depth["left forearm"][0], 3))
    # a thinner core: the forearm is less deep, and deeper with no margin at all
    thin = limb_intrusions(c, across, margin=0.04)["right forearm"][0]
    full = limb_intrusions(c, across, margin=0.0)["right forearm"][0]
    assert thin < depth["right forearm"][1] < full


@pytest.mark.parametrize("height", [1.5, 1.92])
def test_limb_intrusions_scale_with_the_height(height):
    k = height / REFERENCE_HEIGHT
    ref, c = Character(), Character(height)
    for pose in (None, ACROSS_DEG):
        expected = limb_intrusions(ref, _bone_frames(ref, pose), margin=0.015)
        depth = limb_intrusions(c, _bone_frames(c, pose), margin=0.015 * k)  # the whole body, margin too, scaled
        for name, d in expected.items():
            np.testing.assert_allclose(depth[name], k * d, rtol=1e-9, atol=1e-12, err_msg=name)


def _brute_force_gap(a, b, n=401):
    t = np.linspace(0.0, 1.0, n)
    pa = a[0] + t[:, None] * (a[1] - a[0])
    pb = b[0] + t[:, None] * (b[1] - b[0])
    ra = a[2] + t * (a[3] - a[2])
    rb = b[2] + t * (b[3] - b[2])
    d = np.linalg.norm(pa[:, None] - pb[None], axis=-1) - ra[:, None] - rb[None]
    return d.min()


def test_capsule_contact_matches_a_dense_sampling_of_both_axes():
    from asmm.character.volumes import capsule_contact

    rng = np.random.default_rng(3)
    for _ in range(200):
        a = (rng.normal(size=3) * 0.1, rng.normal(size=3) * 0.1, 0.03, 0.03)
        b = (rng.normal(size=3) * 0.1, rng.normal(size=3) * 0.1, 0.02, 0.02)
        gap, normal = capsule_contact(a, b)
        assert gap == pytest.approx(_brute_force_gap(a, b), abs=1e-3)
        assert np.linalg.norm(normal) == pytest.approx(1.0)
        moved = (a[0] + 0.01 * normal, a[1] + 0.01 * normal, a[2], a[3])
        assert capsule_contact(moved, b)[0] > gap - 1e-9  # moving a along the normal does not close the gap


def test_capsule_contact_of_crossed_and_parallel_capsules():
    from asmm.character.volumes import capsule_contact

    crossed = capsule_contact(([-0.1, 0, 0], [0.1, 0, 0], 0.03, 0.03), ([0, -0.1, 0], [0, 0.1, 0], 0.03, 0.03))
    assert crossed[0] == pytest.approx(-0.06)  # the axes meet: overlapping by both radii
    gap, normal = capsule_contact(([0, 0, 0.1], [0, 0.2, 0.1], 0.03, 0.01), ([0, 0, 0], [0, 0.2, 0], 0.03, 0.01))
    assert gap == pytest.approx(0.1 - 0.06)  # parallel axes: measured at the starts, the thick ends
    np.testing.assert_allclose(normal, [0, 0, 1], atol=1e-12)
    point = capsule_contact(([0, 0, 0], [0, 0, 0], 0.01, 0.01), ([0.5, 0, 0], [0.5, 0, 0], 0.01, 0.01))
    assert point[0] == pytest.approx(0.48)
