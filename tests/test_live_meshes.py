import numpy as np

from asmm.character.body import Character
from asmm.character.volumes import body_ellipsoids, limb_capsules
from asmm.live.meshes import LimbMeshes, body_meshes, colour_u8, unit_sphere
from asmm.render.shading import COLOURS


def test_the_fixed_body_is_the_ellipsoids_of_the_volumes_in_their_colours():
    meshes = body_meshes(1.6)
    ellipsoids = body_ellipsoids(1.6)
    assert [m.name for m in meshes] == [e.name for e in ellipsoids]
    for mesh, e in zip(meshes, ellipsoids):
        y = (mesh.vertices - e.centre) / e.radii
        assert np.allclose(np.linalg.norm(y, axis=1), 1.0)
        assert mesh.colour == colour_u8(e.material)
    v, f = unit_sphere()
    assert f.max() < len(v)


def test_limb_meshes_follow_the_bones_and_the_capsule_radii():
    character = Character()
    limbs = LimbMeshes(character)
    assert limbs.colours == ("shirt", "skin", "palm")
    frames = character.rest_bone_frames()
    vertices = limbs.vertices(frames)
    for colour in limbs.colours:
        assert vertices[colour].dtype == np.float32
        assert limbs.faces[colour].max() < len(vertices[colour])
    # the upper arm: every vertex within the capsule between shoulder and elbow (it is the first capsule)
    upper, _, _ = limb_capsules("right")
    a, b = frames[upper.start][:3, 3], frames[upper.end][:3, 3]
    n = len(vertices["shirt"]) // 4
    points = vertices["shirt"][:n].astype(float)
    t = np.clip((points - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
    gap = np.linalg.norm(points - (a + t[:, None] * (b - a)), axis=1)
    assert gap.max() <= upper.start_radius + 1e-6 and gap.min() >= upper.end_radius - 1e-3
    assert colour_u8("skin") == tuple(round(255 * c) for c in COLOURS["skin"])


def test_a_pose_moves_the_vertices():
    character = Character()
    limbs = LimbMeshes(character)
    q = {name: np.zeros((1, chain.n_dof)) for name, chain in character.chains.items()}
    rest = limbs.vertices({k: v[0] for k, v in character.bone_frames(q).items()})
    q["right_arm"][0, 1] = 1.0
    moved = limbs.vertices({k: v[0] for k, v in character.bone_frames(q).items()})
    assert not np.allclose(rest["shirt"], moved["shirt"])


def test_the_palm_shows_on_the_palm_face_only():
    from asmm.character.hand import PALM_NORMALS

    character = Character()
    limbs = LimbMeshes(character)
    frames = character.rest_bone_frames()
    palm = limbs.vertices(frames)["palm"].astype(float)
    n = len(palm) // 2  # the right hand's patch first
    wrist = frames["right_wrist"]
    normal = wrist[:3, :3] @ np.array(PALM_NORMALS["right"])
    out = (palm[:n] - wrist[:3, 3]) @ normal
    radius = limb_capsules("right")[2].start_radius
    assert out.max() > 0.45 * radius  # beyond the hand's face on the palm side
    assert out.min() > 0.0  # nothing on the back of the hand
