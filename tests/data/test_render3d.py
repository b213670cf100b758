"""The 3-D renderer (``app/data/simulate/render3d``): its rasteriser on hand-made scenes, its photos
of ICT heads (deterministic, landmarks on the head, the pose it reports) and the training set's
share of them (``app/asm/simulated.py``).

The photos need the full ICT kit (``../shared``, not in a fresh clone): those tests skip without
it.  The mesh and its ambient occlusion are built once for the module (about 15 s), then each
render costs well under a second at 60 px between the eye corners.
"""

from fractions import Fraction

import numpy as np
import pytest

from app.asm.simulated import is_3d, render_training_set
from app.data.simulate.camera import head_rotation
from app.data.simulate.ict import basis as ict_basis
from app.data.simulate.ict.basis import full_kit_path
from app.data.simulate.render3d.raster import front_facing, rasterise

EYE_PX = 60.0
SEEDS = (11, 12)
INNER = np.arange(15, 80)          # brows, eyes, nose, mouth: never on the silhouette
NOSE = np.arange(49, 60)


# -- the rasteriser on hand-made scenes --------------------------------------------------------------

def _front(triangle):
    """The triangle's corners in the winding ``rasterise`` keeps (front-facing)."""
    xy = np.asarray(triangle, float)
    return xy if front_facing(xy, np.array([[0, 1, 2]]))[0] else xy[[0, 2, 1]]


def _scene(*triangles_and_depths):
    xy, depth, tris = [], [], []
    for corners, d in triangles_and_depths:
        tris.append(np.arange(3) + len(xy))
        xy.extend(_front(corners))
        depth.extend([d] * 3)
    return np.array(xy), np.array(depth, float), np.array(tris)


def test_the_nearer_of_two_overlapping_triangles_wins_whatever_their_order():
    big = ((-1.0, -1.0), (20.0, -1.0), (-1.0, 20.0))          # covers the top-left of a 12 x 12 image
    small = ((2.0, 2.0), (9.0, 2.0), (2.0, 9.0))
    for near, far in ((0, 1), (1, 0)):
        pieces = [None, None]
        pieces[near], pieces[far] = (small, 5.0), (big, 1.0)      # larger depth is nearer
        xy, depth, tris = _scene(*pieces)
        cover = rasterise(xy, depth, tris, (12, 12))
        seen = cover.image(cover.triangles, background=-1)
        assert seen[3, 3] == near and seen[5, 4] == near          # inside the small one
        assert seen[0, 0] == far and seen[1, 10] == far           # the big one only
        assert seen[11, 11] == -1                                  # neither
        inside_small = np.zeros((12, 12), bool)
        yy, xx = np.mgrid[0:12, 0:12]
        inside_small[(xx >= 2) & (yy >= 2) & (xx + yy <= 11)] = True
        assert np.array_equal(seen == near, inside_small)
    # The far one in front instead: the small one vanishes.
    xy, depth, tris = _scene((small, 1.0), (big, 5.0))
    assert set(rasterise(xy, depth, tris, (12, 12)).triangles.tolist()) == {1}


def test_a_tie_in_depth_goes_to_the_higher_triangle():
    square = ((0.0, 0.0), (10.0, 0.0), (0.0, 10.0))
    xy, depth, tris = _scene((square, 2.0), (square, 2.0))
    assert set(rasterise(xy, depth, tris, (6, 6)).triangles.tolist()) == {1}


@pytest.mark.parametrize("edge, first_column", [(1.6, 2), (2.0, 2), (2.4, 3)])
def test_pixel_x_is_sampled_at_the_point_x(edge, first_column):
    """OpenCV's convention (the landmarks'): pixel (x, y) is the point (x, y); a centre on an
    edge is inside.  A half-pixel convention would put column 2 inside an edge at x = 2.4."""
    xy, depth, tris = _scene((((edge, -100.0), (edge, 100.0), (100.0, 0.0)), 1.0))
    mask = rasterise(xy, depth, tris, (5, 8)).mask()
    assert np.all(mask[:, first_column:]) and not np.any(mask[:, :first_column])


def test_barycentric_weights_sum_to_one_and_interpolate_the_pixel_centre():
    corners = ((1.3, 0.7), (14.6, 3.2), (4.1, 11.8))
    xy, depth, tris = _scene((corners, 1.0))
    cover = rasterise(xy, depth, tris, (13, 16))
    assert len(cover.pixels) > 50
    assert np.all(cover.weights >= -1e-6) and np.all(cover.weights <= 1 + 1e-6)
    assert np.allclose(cover.weights.sum(1), 1.0, atol=1e-5)
    centres = np.column_stack([cover.pixels % 16, cover.pixels // 16]).astype(float)
    assert np.abs(cover.interpolate_vertices(xy, tris) - centres).max() < 1e-3
    # The covered area is the triangle's (pixel centres inside it), within its perimeter.
    (ax, ay), (bx, by) = xy[1] - xy[0], xy[2] - xy[0]
    area = 0.5 * abs(ax * by - ay * bx)
    perimeter = sum(np.linalg.norm(xy[k] - xy[k - 1]) for k in range(3))
    assert abs(len(cover.pixels) - area) < perimeter / 2


def test_back_faces_are_culled_unless_asked():
    xy, depth, tris = _scene((((1.0, 1.0), (8.0, 1.0), (1.0, 8.0)), 1.0))
    back = tris[:, [0, 2, 1]]
    assert len(rasterise(xy, depth, back, (10, 10)).pixels) == 0
    both = rasterise(xy, depth, back, (10, 10), cull_back=False)
    assert np.array_equal(both.mask(), rasterise(xy, depth, tris, (10, 10)).mask())


# -- photos of ICT heads ------------------------------------------------------------------------

@pytest.fixture(scope="module")
def mesh():
    if not full_kit_path().is_file():
        pytest.skip(f"{full_kit_path()} is absent (the full ICT mesh is not in a fresh clone)")
    from app.data.simulate.render3d.head_mesh import default_head_mesh
    from app.data.simulate.render3d.photo import generic_occlusion

    mesh = default_head_mesh()
    generic_occlusion(mesh)                       # the one-off ~15 s, outside any test's own work
    return mesh


@pytest.fixture(scope="module")
def renders(mesh):
    """Seed -> Rendered, each at 60 px between the eye corners, drawn once for the module."""
    from app.data.simulate.render3d.photo import render_head

    return {seed: render_head(np.random.default_rng(seed), EYE_PX, mesh=mesh) for seed in SEEDS}


def test_same_seed_same_photo_and_points(mesh, renders):
    from app.data.simulate.render3d.photo import render_head

    first = renders[SEEDS[0]]
    again = render_head(np.random.default_rng(SEEDS[0]), EYE_PX, mesh=mesh)
    assert again.image.tobytes() == first.image.tobytes()
    assert again.points.tobytes() == first.points.tobytes()
    assert again.meta == first.meta
    # The camera's effects come last: without them the landmarks are the same, the pixels not.
    plain = render_head(np.random.default_rng(SEEDS[0]), EYE_PX, effects=False, mesh=mesh)
    assert np.array_equal(plain.points, first.points)
    assert plain.image.shape == first.image.shape and not np.array_equal(plain.image, first.image)


def test_different_seeds_differ(renders):
    a, b = (renders[s] for s in SEEDS)
    assert a.image.shape != b.image.shape or not np.array_equal(a.image, b.image)
    assert np.abs(a.points - b.points).max() > 1.0
    assert a.meta != b.meta


def test_photo_and_points_are_well_formed(renders):
    for r in renders.values():
        h, w = r.image.shape[:2]
        assert r.image.dtype == np.uint8 and r.image.ndim == 3 and r.image.shape[2] == 3
        assert r.points.shape == (80, 2) and np.all(np.isfinite(r.points))
        assert np.all(r.points[INNER] >= 0) and np.all(r.points[INNER] <= [w - 1, h - 1])
        assert np.all(r.points >= -0.1 * w) and np.all(r.points <= [1.1 * w, 1.1 * h])   # the chin may touch the edge
        eye = np.linalg.norm(r.points[31] - r.points[44])
        assert 0.6 * EYE_PX < eye < 1.1 * EYE_PX              # yaw shortens it, up to 45 degrees
        assert r.image.std() > 10                              # not a blank picture
        assert r.meta["supersampling"] == 3                    # 150 px between the corners / 60, rounded up
        for key in ("label", "yaw", "pitch", "roll", "gaze", "hair", "glasses"):
            assert key in r.meta


def test_the_landmarks_lie_on_the_head(mesh, monkeypatch):
    """The head's rasterised coverage (skin, eyes, mouth, hair) is under every inner landmark, the
    nose's points are on skin, and the jaw's points on the covered region's edge or just inside."""
    from app.data.simulate.render3d import photo
    from app.data.simulate.render3d.head_mesh import SKIN

    seen = {}

    def capture_surfaces(*args, **kwargs):
        seen["surfaces"] = out = real_surfaces(*args, **kwargs)
        return out

    def capture_raster(*args, **kwargs):
        seen["cover"] = out = real_rasterise(*args, **kwargs)
        return out

    real_surfaces, real_rasterise = photo._surfaces, photo.rasterise
    monkeypatch.setattr(photo, "_surfaces", capture_surfaces)
    monkeypatch.setattr(photo, "rasterise", capture_raster)
    for seed in (21, 22):
        r = photo.render_head(np.random.default_rng(seed), EYE_PX, effects=False, mesh=mesh)
        cover, s = seen["cover"], r.meta["supersampling"]
        big = np.round(r.points * s + (s - 1) / 2).astype(int)        # photo pixel -> large image's
        mask = cover.mask()
        assert mask[big[INNER, 1], big[INNER, 0]].all(), seed
        seen_triangle = cover.image(cover.triangles, background=-1)[big[NOSE, 1], big[NOSE, 0]]
        assert np.all(seen["surfaces"].material[seen_triangle] == SKIN), seed
        reach = 2 * s                                                     # two photo pixels
        for x, y in big[:15]:
            window = mask[max(0, y - reach):y + reach + 1, max(0, x - reach):x + reach + 1]
            assert window.any(), (seed, x, y)


def test_the_eye_line_turns_with_the_reported_pose(renders):
    """The outer eye corners' line leans as the reported yaw, pitch and roll lean a level line."""
    for r in renders.values():
        m = r.meta
        level = head_rotation(m["yaw"], m["pitch"], m["roll"]) @ np.array([1.0, 0.0, 0.0])
        expected = np.degrees(np.arctan2(level[1], level[0]))
        d = r.points[44] - r.points[31]
        assert abs(np.degrees(np.arctan2(d[1], d[0])) - expected) < 2.5, m


# -- the training set's share of 3-D renders --------------------------------------------------------

EXACT_SHARES = [Fraction(k, 100) for k in (0, 10, 25, 29, 30, 50, 57, 58, 75, 100)]


# 0.29, 0.57 and 0.58 are the shares whose products with 100 fall just short in floating point.
@pytest.mark.parametrize("share", EXACT_SHARES, ids=str)
@pytest.mark.parametrize("count", [100, 3000])
def test_is_3d_gives_the_share_of_faces_evenly_spread(count, share):
    chosen = np.flatnonzero([is_3d(i, float(share)) for i in range(count)])
    assert len(chosen) == count * share                         # an integer for these counts and shares
    if len(chosen) > 1:
        gaps = np.diff(chosen)
        assert gaps.max() - gaps.min() <= 1                     # evenly spread
        assert chosen[0] < 1 / share and count - 1 - chosen[-1] < 1 / share


def test_share_zero_gives_no_3d_face_and_one_gives_all():
    assert not any(is_3d(i, 0.0) for i in range(1000))
    assert all(is_3d(i, 1.0) for i in range(1000))


def test_a_2d_training_set_does_not_need_the_kit(monkeypatch, tmp_path):
    """``share_3d=0`` renders with the 2-D painter only (about 3 s for 10 faces); a share above 0
    without the kit is one clear error before any rendering."""
    missing = tmp_path / "ict_facekit_light.npz"
    monkeypatch.setattr(ict_basis, "full_kit_path", lambda: missing)
    greys, shapes, detections, metas = render_training_set(10, seed=5, share_3d=0.0)
    assert len(greys) == len(shapes) == len(detections) == len(metas) == 10
    assert all(g.dtype == np.uint8 and g.ndim == 2 for g in greys)
    assert all(s.shape == (80, 2) and np.all(np.isfinite(s)) for s in shapes)
    assert sum(d is not None for d in detections) >= 8
    with pytest.raises(ValueError, match="ict_facekit_light.*--share-3d 0"):
        render_training_set(10, seed=5, share_3d=0.5)


@pytest.mark.parametrize("share", ["1.5", "-0.1", "nan"])
def test_cli_refuses_a_share_outside_0_to_1(tmp_path, share):
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "app", "asm", "train", "--simulated", "--count", "10",
                        "--share-3d", share, "-o", str(tmp_path / "m.npz")], capture_output=True, text=True)
    assert r.returncode == 2 and "--share-3d must be between 0 and 1" in r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "m.npz").exists()
