"""The render package's modules: small, documented, importing one way, no private names across modules."""

import ast
import importlib
from pathlib import Path

import numpy as np
import pytest

import asmm.render
from asmm.character.body import Character
from asmm.errors import InvalidInputError
from asmm.render.checks import check_output_path, check_size, check_time
from asmm.render.outlines import N_VERTICES, capsule_polygons, convex_hull, pad_polygon
from asmm.render.scene import FrameRenderer

PACKAGE = Path(asmm.render.__file__).parent
MODULES = sorted(p.stem for p in PACKAGE.glob("*.py") if p.stem != "__init__")


def _render_imports(name):
    """(module imported from asmm.render, names imported) for each relative import of ``name``."""
    tree = ast.parse((PACKAGE / f"{name}.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            yield node.module, [a.name for a in node.names]


@pytest.mark.parametrize("name", MODULES)
def test_module_is_small_documented_and_exports_what_it_lists(name):
    module = importlib.import_module(f"asmm.render.{name}")
    assert len((PACKAGE / f"{name}.py").read_text().splitlines()) <= 500
    assert module.__doc__ and module.__doc__.strip()
    assert module.__all__ and all(hasattr(module, n) and not n.startswith("_") for n in module.__all__)


@pytest.mark.parametrize("name", MODULES)
def test_no_private_name_is_imported_from_another_module(name):
    for source, names in _render_imports(name):
        assert not [n for n in names if n.startswith("_")], f"{name} imports private names of {source}"


def test_imports_between_render_modules_have_no_cycle():
    graph = {name: {source for source, _ in _render_imports(name)} for name in MODULES}
    done, path = set(), []

    def visit(node):
        assert node not in path, f"import cycle: {' -> '.join(path + [node])}"
        if node in done:
            return
        path.append(node)
        for nxt in graph.get(node, ()):
            visit(nxt)
        path.pop()
        done.add(node)

    for name in MODULES:
        visit(name)


# ---------------------------------------------------------------------- outlines
def test_capsule_of_two_equal_discs_at_one_point_is_that_disc():
    centre, r = np.array([[10.0, 20.0]]), np.array([3.0])
    poly = capsule_polygons(centre, centre, r, r)
    assert poly.shape == (1, N_VERTICES, 2)
    assert np.allclose(np.linalg.norm(poly[0] - centre[0], axis=1), 3.0)


def test_capsule_outline_holds_both_discs_and_tapers():
    p0, p1 = np.array([[0.0, 0.0]]), np.array([[10.0, 0.0]])
    poly = capsule_polygons(p0, p1, np.array([2.0]), np.array([1.0]))[0]
    assert poly[:, 0].min() == pytest.approx(-2.0) and poly[:, 0].max() == pytest.approx(11.0)
    assert 1.9 < np.abs(poly[:, 1]).max() <= 2.0  # the tangent points are the widest vertices
    assert np.abs(poly[poly[:, 0] > 10.0, 1]).max() <= 1.0 + 1e-9


def test_convex_hull_and_padding():
    hull = convex_hull([[0, 0], [2, 0], [1, 1], [2, 2], [0, 2], [1, 0]])
    assert sorted(map(tuple, hull.tolist())) == [(0, 0), (0, 2), (2, 0), (2, 2)]
    padded = pad_polygon(hull)
    assert padded.shape == (N_VERTICES, 2) and np.array_equal(padded[3:], np.repeat(hull[-1:], N_VERTICES - 3, 0))
    many = np.stack([np.cos(np.linspace(0, 6, 40)), np.sin(np.linspace(0, 6, 40))], axis=1)
    assert pad_polygon(many).shape == (N_VERTICES, 2)


# ---------------------------------------------------------------------- checks
def test_checks_return_converted_values():
    assert check_size([64, np.int64(48)]) == (64, 48)
    assert check_time(np.float32(1.5)) == 1.5
    assert check_output_path("a/B.PNG", (".png",)) == Path("a/B.PNG")
    with pytest.raises(InvalidInputError, match=r"size\[1\] \(height\) must be >= 32, got -3"):
        check_size((40, -3))
    assert check_size((33, 32)) == (33, 32)  # odd sizes make PNGs and GIFs; an MP4 needs even ones
    with pytest.raises(InvalidInputError, match=r"size must be even for an MP4 \(H.264, yuv420p\), got \(33, 32\)"):
        check_size((33, 32), even=True)
    with pytest.raises(InvalidInputError, match="path must be a file path ending in .png, got 3"):
        check_output_path(3, (".png",))


# ---------------------------------------------------------------------- renderer
def test_the_renderer_and_the_camera_default_to_the_videos_size():
    import inspect

    from asmm.render import video
    from asmm.render.camera import DEFAULT_SIZE, view_camera

    c = Character()
    assert video.DEFAULT_SIZE is DEFAULT_SIZE == (540, 720)
    assert all(inspect.signature(f).parameters["size"].default is DEFAULT_SIZE
               for f in (video.render_frame, video.render_frames, video.write_png, video.write_video))
    assert view_camera(c).size == DEFAULT_SIZE
    renderer = FrameRenderer(c)
    assert renderer.size == renderer.camera.size == DEFAULT_SIZE
    assert renderer.draw(c.rest_bone_frames()).shape == (DEFAULT_SIZE[1], DEFAULT_SIZE[0], 3)


def test_legend_can_be_switched_off_and_only_the_corner_changes():
    c = Character()
    frames = c.rest_bone_frames()
    renderer = FrameRenderer(c, (160, 120))
    with_legend = renderer.draw(frames).astype(int)
    renderer.legend = ()
    without = renderer.draw(frames).astype(int)
    changed = np.any(with_legend != without, axis=2)
    rows, cols = np.nonzero(changed)
    assert changed.any() and rows.max() < 30 and cols.max() < 80
