import numpy as np
import pytest

from app.landmarks import COMPONENTS, convert, correspondence, get_layout, layout_names
from app.landmarks.curves import resample_curve, smooth_curve

ALL = ("face80", "ibug68", "muct76", "ar22")


@pytest.mark.parametrize("name", ALL)
def test_layout_structure(name):
    lay = get_layout(name)
    assert lay.name == name and lay.n_points == len(lay.point_names)
    assert set(COMPONENTS) <= set(lay.components)
    covered = np.concatenate([np.asarray(v) for v in lay.components.values()])
    assert sorted(covered.tolist()) == list(range(lay.n_points))
    assert np.array_equal(lay.mirror[lay.mirror], np.arange(lay.n_points))
    assert lay.tree["FACE"] == ("UF", "LF")
    assert set(lay.tree["UF"]) | set(lay.tree["LF"]) == set(COMPONENTS)
    assert "paper15" in lay.control_sets and "all" in lay.control_sets
    for idx in lay.anatomy.values():
        assert 0 <= idx < lay.n_points
    assert np.array_equal(np.sort(lay.node_indices("FACE")), np.arange(lay.n_points))


def test_builtin_names():
    assert set(ALL) <= set(layout_names())
    with pytest.raises(ValueError, match="unknown layout"):
        get_layout("face81")


@pytest.mark.parametrize("name", ("face80", "ibug68", "muct76"))
def test_paper15_matches_sect_5_4(name):
    lay = get_layout(name)
    controls = lay.control_set("paper15")
    assert len(controls) == 15 and len(set(controls.tolist())) == 15
    counts = {c: sum(int(i) in lay.components[c] for i in controls) for c in COMPONENTS}
    assert counts == {"LB": 3, "RB": 3, "LE": 2, "RE": 2, "MS": 4, "FC": 1, "NS": 0}


@pytest.mark.parametrize("name", ALL)
def test_mirror_maps_left_names_to_right(name):
    lay = get_layout(name)
    for anat, i in lay.anatomy.items():
        if anat.startswith("left_") and anat.replace("left_", "right_", 1) in lay.anatomy:
            assert lay.mirror[i] == lay.anatomy[anat.replace("left_", "right_", 1)]


def test_mirror_of_symmetric_face80_is_consistent():
    # The simulated mean face is near-symmetric: flipping x and re-indexing by the mirror map
    # must give back nearly the same face.
    from app.data.simulate.identity import build_neutral, MEASUREMENTS
    m = {k: (v[0], v[0]) if k in ("fissure_length", "fissure_height", "canthal_tilt_deg", "brow_height",
                                  "brow_inner_height", "brow_outer_height", "brow_arch",
                                  "brow_inner_offset", "brow_outer_offset") else v[0]
         for k, v in MEASUREMENTS.items()}
    face = build_neutral(m)[:, :2]
    flipped = face * np.array([-1.0, 1.0])
    assert np.abs(flipped[get_layout("face80").mirror] - face).max() < 1e-6


def test_correspondence_face80_ibug68():
    pairs = correspondence("face80", "ibug68")
    assert len(pairs) >= 17
    names80 = get_layout("face80").point_names
    assert (names80.index("mouth_right"), 48) in pairs
    assert correspondence("ibug68", "face80") == [(b, a) for a, b in pairs] or \
        sorted(correspondence("ibug68", "face80")) == sorted((b, a) for a, b in pairs)


def _ibug_like_shape():
    from app.data.simulate.identity import sample_identity
    face80 = sample_identity(np.random.default_rng(3)).points3d[:, :2] * 2 + 300
    return convert(face80, "face80", "ibug68"), face80


def test_ibug68_face80_round_trip():
    ibug, _ = _ibug_like_shape()
    back = convert(convert(ibug, "ibug68", "face80"), "face80", "ibug68")
    iod = np.linalg.norm(ibug[36] - ibug[45])
    error = np.linalg.norm(back - ibug, axis=1) / iod
    brows = np.r_[17:27]
    assert np.delete(error, brows).max() < 0.01
    # Brow points are re-spaced by arc length along the same curve.
    for brow in (np.r_[17:22], np.r_[22:27]):
        dense = smooth_curve(ibug[brow], samples_per_segment=64)
        d = np.min(np.linalg.norm(back[brow, None] - dense[None], axis=2), axis=1)
        assert d.max() / iod < 0.005
    # Shared anatomical points convert exactly.
    f80 = convert(ibug, "ibug68", "face80")
    for a, b in correspondence("face80", "ibug68"):
        if get_layout("face80").point_names[a] not in ("right_face_top", "left_face_top"):
            assert np.allclose(f80[a], ibug[b])


def test_converted_points_lie_on_source_curves():
    ibug, _ = _ibug_like_shape()
    f80 = convert(ibug, "ibug68", "face80")
    dense = smooth_curve(ibug[0:17], samples_per_segment=32)
    dist = np.min(np.linalg.norm(f80[0:15, None] - dense[None], axis=2), axis=1)
    assert dist.max() < 5e-3 * np.linalg.norm(ibug[36] - ibug[45])


def test_convert_batches_and_rejects_bad_input():
    ibug, _ = _ibug_like_shape()
    batch = np.stack([ibug, ibug + 5])
    out = convert(batch, "ibug68", "face80")
    assert out.shape == (2, 80, 2) and np.allclose(out[1] - out[0], 5)
    with pytest.raises(ValueError, match="68 points"):
        convert(ibug[:60], "ibug68", "face80")
    with pytest.raises(ValueError, match="NaN"):
        convert(np.full((68, 2), np.nan), "ibug68", "face80")
    with pytest.raises(ValueError, match="no conversion"):
        convert(np.zeros((22, 2)), "ar22", "face80")


def test_face80_to_ar22_places_jaw_at_mouth_height():
    _, face80 = _ibug_like_shape()
    ar22 = convert(face80, "face80", "ar22")
    ar = get_layout("ar22").eye_frame(ar22).apply(ar22)
    f80 = get_layout("face80").eye_frame(face80).apply(face80)
    mouth_y = 0.5 * (f80[60, 1] + f80[66, 1])
    assert abs(ar[20, 1] - mouth_y) < 0.005 and abs(ar[21, 1] - mouth_y) < 0.005
    face80 = f80
    assert ar[20, 0] < face80[60, 0] < face80[66, 0] < ar[21, 0]


def test_resample_curve_keeps_ends_and_spacing():
    pts = np.array([[0, 0], [1, 0.2], [2, 0.1], [3, 0.0]], float)
    out = resample_curve(pts, 7)
    assert np.allclose(out[0], pts[0]) and np.allclose(out[-1], pts[-1])
    gaps = np.linalg.norm(np.diff(smooth_curve(out, samples_per_segment=1), axis=0), axis=1)
    assert gaps.std() / gaps.mean() < 0.1


def test_overlay_on_real_photos(helen_dir, muct_dir):
    # Converted real annotations must overlay their photos: face80 contour/lid/lip points lie on the
    # annotated curves, and the shared points are where the annotator put them.
    from app.data.readers import read_muct_csv, read_photo_folder

    items = read_photo_folder(helen_dir, 68)[:50]
    for _, shape in items:
        f80 = convert(shape, "ibug68", "face80")
        iod = np.linalg.norm(shape[36] - shape[45])
        for src, dst in (((0, 17), (0, 15)), ((48, 60), (60, 72))):
            dense = smooth_curve(shape[src[0]:src[1]], closed=src == (48, 60), samples_per_segment=32)
            d = np.min(np.linalg.norm(f80[dst[0]:dst[1], None] - dense[None], axis=2), axis=1)
            assert d.max() / iod < 0.01
    names, shapes, available = read_muct_csv(muct_dir / "muct76-opencv-derived.csv")
    full = np.nonzero(available.all(1))[0][:50]
    for k in full:
        f80 = convert(shapes[k], "muct76", "face80")
        iod = np.linalg.norm(shapes[k][27] - shapes[k][32])
        assert np.linalg.norm(f80[39] - shapes[k][31]) < 1e-9            # pupil
        dense = smooth_curve(shapes[k][0:15], samples_per_segment=32)
        d = np.min(np.linalg.norm(f80[0:15, None] - dense[None], axis=2), axis=1)
        assert d.max() / iod < 0.01
