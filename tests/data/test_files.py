import json

import numpy as np
import pytest

from app.data.pairs import PairsArchive
from app.data.readers import read_ckplus, read_pts_pairs
from app.data.shapes_io import read_json_shape, read_pts, read_shape, write_json_shape, write_pts


def _shape(n=68, seed=0):
    return np.random.default_rng(seed).uniform(10, 500, (n, 2)).round(3)


def test_pts_round_trip(tmp_path):
    s = _shape()
    write_pts(tmp_path / "a.pts", s)
    assert np.allclose(read_pts(tmp_path / "a.pts", 68), s)


def test_json_round_trip(tmp_path):
    s = _shape(80)
    write_json_shape(tmp_path / "a.json", s, "face80")
    points, layout = read_json_shape(tmp_path / "a.json")
    assert layout == "face80" and np.allclose(points, s)
    assert read_shape(tmp_path / "a.json")[1] == "face80"


@pytest.mark.parametrize("text, message", [
    ("", "empty"),
    ("hello world", "outside the point block"),
    ("version: 1\n{\n1 2\n}\n", "no 'n_points'"),
    ("version: 1\nn_points: 3\n{\n1 2\n3 4\n}\n", "header says 3 points, file has 2"),
    ("version: 1\nn_points: 2\n{\n1 2\nx 4\n}\n", "not a number"),
    ("version: 1\nn_points: 2\n{\n1 2\nnan 4\n}\n", "NaN"),
])
def test_malformed_pts(tmp_path, text, message):
    f = tmp_path / "bad.pts"
    f.write_text(text)
    with pytest.raises(ValueError, match=message):
        read_pts(f)


def test_wrong_point_count_and_binary(tmp_path):
    write_pts(tmp_path / "a.pts", _shape(22))
    with pytest.raises(ValueError, match="expected 68 points, found 22"):
        read_pts(tmp_path / "a.pts", 68)
    (tmp_path / "b.pts").write_bytes(b"\xff\xfe\x00\x81binary")
    with pytest.raises(ValueError, match="not a text file"):
        read_pts(tmp_path / "b.pts")
    with pytest.raises(ValueError, match="no such file"):
        read_pts(tmp_path / "missing.pts")


@pytest.mark.parametrize("doc, message", [
    ("{", "not valid JSON"),
    ('{"points": "abc"}', "list of \\[x, y\\]"),
    ('{"points": [[1, 2], [3, NaN]]}', "NaN"),
    ('{"format": "other", "points": [[1, 2]]}', "is not 'mien-shape'"),
    ('{"version": 99, "points": [[1, 2]]}', "newer"),
    ('[]', "N x 2"),
])
def test_malformed_json(tmp_path, doc, message):
    f = tmp_path / "bad.json"
    f.write_text(doc)
    with pytest.raises(ValueError, match=message):
        read_json_shape(f)


def _archive(k=4, n=22):
    rng = np.random.default_rng(1)
    neutral = rng.uniform(0, 100, (k, n, 2))
    return PairsArchive(neutral, neutral + 1, np.array([f"s{i // 2}" for i in range(k)]),
                        np.array(["smile", "anger"] * (k // 2)), "ar22", np.linspace(0.5, 1, k))


def test_pairs_round_trip(tmp_path):
    a = _archive()
    a.save(tmp_path / "p.npz")
    b = PairsArchive.load(tmp_path / "p.npz")
    assert b.layout == "ar22" and np.allclose(b.neutral, a.neutral) and np.allclose(b.intensity, a.intensity)
    assert list(b.label) == ["happy", "anger"] * 2        # canonical labels
    assert list(b.subjects) == ["s0", "s1"]


def test_pairs_rejects_bad(tmp_path):
    with pytest.raises(ValueError, match="neutral must be"):
        PairsArchive(np.zeros((2, 21, 2)), np.zeros((2, 21, 2)), ["a", "b"], ["x", "y"], "ar22")
    with pytest.raises(ValueError, match="NaN"):
        PairsArchive(np.full((1, 22, 2), np.nan), np.zeros((1, 22, 2)), ["a"], ["x"], "ar22")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not a pairs archive"):
        PairsArchive.load(tmp_path / "junk.npz")
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    with pytest.raises(ValueError, match="missing"):
        PairsArchive.load(tmp_path / "other.npz")


def test_pairs_save_is_atomic(tmp_path, monkeypatch):
    target = tmp_path / "p.npz"
    _archive().save(target)
    before = target.read_bytes()

    def boom(*a, **k):
        raise OSError("disk full")
    monkeypatch.setattr(np, "savez_compressed", boom)
    with pytest.raises(OSError):
        _archive(6).save(target)
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["p.npz"]


def _write_ck_sequence(root, subject, seq, frames, emotion):
    lm = root / "Landmarks" / subject / seq
    lm.mkdir(parents=True)
    rng = np.random.default_rng(frames)
    for f in range(1, frames + 1):
        pts = rng.uniform(1, 600, (68, 2))
        (lm / f"{subject}_{seq}_{f:08d}_landmarks.txt").write_text(
            "\n".join(f"   {x:.7e}   {y:.7e}" for x, y in pts) + "\n")
    if emotion is not None:
        em = root / "Emotion" / subject / seq
        em.mkdir(parents=True)
        (em / f"{subject}_{seq}_{frames:08d}_emotion.txt").write_text(f"   {emotion:.7e}\n")


def test_ckplus_reader(tmp_path):
    _write_ck_sequence(tmp_path, "S005", "001", 11, 3)
    _write_ck_sequence(tmp_path, "S010", "002", 14, 5)
    _write_ck_sequence(tmp_path, "S010", "004", 9, None)       # unlabelled: skipped
    pairs = read_ckplus(tmp_path)
    assert pairs.layout == "ibug68" and len(pairs) == 2
    assert list(pairs.label) == ["disgust", "happy"] and list(pairs.subject) == ["S005", "S010"]
    first = np.loadtxt(tmp_path / "Landmarks/S005/001/S005_001_00000001_landmarks.txt")
    assert np.allclose(pairs.neutral[0], first - 1.0)


def test_ckplus_reader_errors(tmp_path):
    with pytest.raises(ValueError, match="Landmarks/ and Emotion/"):
        read_ckplus(tmp_path)
    _write_ck_sequence(tmp_path, "S005", "001", 3, 9)
    with pytest.raises(ValueError, match="unknown CK\\+ emotion code 9"):
        read_ckplus(tmp_path)


def test_pts_pairs_reader(tmp_path):
    for name in ("anna", "bob"):
        write_pts(tmp_path / f"{name}_neutral.pts", _shape(68, 1))
        write_pts(tmp_path / f"{name}_smile.pts", _shape(68, 2))
    write_json_shape(tmp_path / "bob_surprise.json", _shape(68, 3))
    pairs = read_pts_pairs(tmp_path)
    assert pairs.layout == "ibug68" and len(pairs) == 3
    assert sorted(pairs.label.tolist()) == ["happy", "happy", "surprise"]


def test_ar22_reader(ar22_dir):
    from app.data.readers import read_ar22
    pairs = read_ar22(ar22_dir)
    assert pairs.layout == "ar22" and len(pairs.subjects) >= 100
    assert set(pairs.label) == {"happy", "anger"}


def test_muct_reader(muct_dir):
    from app.data.readers import read_muct_csv
    names, shapes, available = read_muct_csv(muct_dir / "muct76-opencv-derived.csv")
    assert shapes.shape[1:] == (76, 2) and len(names) == len(shapes) > 3000
    assert available[names == "i000qa-fn"].all()
