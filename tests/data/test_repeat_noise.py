"""Photo-to-photo variation of a neutral face (app/data/repeat_noise.py) and its sources."""
import json
import subprocess
import sys

import numpy as np
import pytest

from app.data.readers import read_ar22_repeats
from app.data.repeat_noise import format_repeat_rows, repeat_rows, repeat_variation
from app.data.simulate.generator import SOURCES, simulate_repeats
from app.landmarks import convert, get_layout


@pytest.fixture(scope="module")
def ar22_face():
    neutral, _ = simulate_repeats("anthropometric", 1, 0)
    return convert(neutral, "face80", "ar22")[0]


def test_variation_is_marking_noise_and_what_the_eye_corners_alignment_adds(ar22_face):
    lay = get_layout("ar22")
    corners = lay.eye_corners()
    others = np.setdiff1d(np.arange(22), corners)
    chin, nose = lay.anatomy["chin"], lay.anatomy["nose_tip"]
    rng = np.random.default_rng(0)
    k, sd = 4000, 0.01                               # per coordinate, in eye-corner distances
    iod = lay.eye_corner_distance(ar22_face)

    def photos(where):
        noise = np.zeros((2, k, 22, 2))
        noise[:, :, where] = rng.normal(0, sd * iod, (2, k, len(where), 2))
        return ar22_face + noise[0], ar22_face + noise[1]

    rms, mean = repeat_variation(*photos(others), "ar22")
    assert np.allclose(rms[others], 2 * sd, rtol=0.05)   # two photos, two coordinates
    assert np.allclose(rms[corners], 0.0, atol=1e-9) and np.abs(mean).max() < 0.002
    rms, _ = repeat_variation(*photos(corners), "ar22")
    # noisy corners tilt and scale the alignment: the further from the eyes, the larger
    assert 0 < rms[nose] < rms[chin]


def test_a_systematic_shift_is_not_variation(ar22_face):
    first = np.repeat(ar22_face[None], 50, axis=0)
    second = first.copy()
    chin = get_layout("ar22").anatomy["chin"]
    second[:, chin, 1] += 3.0
    rms, mean = repeat_variation(first, second, "ar22")
    assert np.allclose(rms, 0.0, atol=1e-9)
    assert mean[chin, 1] > 0 and np.allclose(np.delete(mean, chin, axis=0), 0.0, atol=1e-9)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="at least two people"):
        repeat_variation(np.zeros((1, 22, 2)), np.zeros((1, 22, 2)), "ar22")
    with pytest.raises(ValueError, match="at least two people"):
        repeat_variation(np.zeros((3, 22, 2)), np.zeros((4, 22, 2)), "ar22")


@pytest.mark.parametrize("source", SOURCES)
def test_simulated_repeats_are_neutral_deterministic_and_noisy(source):
    first, second = simulate_repeats(source, 6, 3)
    again = simulate_repeats(source, 6, 3)
    assert first.shape == second.shape == (6, 80, 2)
    assert np.array_equal(again[0], first) and np.array_equal(again[1], second)
    rms, _ = repeat_variation(first, second, "face80")
    assert 0.003 < rms.mean() < 0.05                 # marking noise and head motion, no expression


def test_rows_compare_each_ar_point(ar22_face):
    rng = np.random.default_rng(1)
    real = [ar22_face + rng.normal(0, 1.0, (30, 22, 2)) for _ in range(2)]
    rows = repeat_rows(*real, *simulate_repeats("anthropometric", 30, 0))
    assert [r["point"] for r in rows] == list(get_layout("ar22").point_names)
    assert all(r["real"] > 0 and r["sim"] > 0 and np.isclose(r["ratio"], r["real"] / r["sim"]) for r in rows)
    assert "real/sim" in format_repeat_rows(rows)


def test_ar_repeats_read(ar22_dir, tmp_path):
    first, second, subject = read_ar22_repeats(ar22_dir)
    assert first.shape == second.shape == (len(subject), 22, 2) and len(subject) >= 100
    assert not np.allclose(first, second)
    (tmp_path / "p-001").mkdir()
    (tmp_path / "p-001" / "p-001-01.pts").write_text((ar22_dir / "points_22/m-001/m-001-01.pts").read_text())
    empty = read_ar22_repeats(tmp_path)
    assert empty[0].shape == (0, 22, 2) and len(empty[2]) == 0


def test_cli_calibrate_reports_repeats(tmp_path, ar22_dir):
    js = tmp_path / "cal.json"
    r = subprocess.run([sys.executable, "-m", "app", "data", "calibrate", "--ar", str(ar22_dir),
                        "--people", "40", "--source", "ict", "--json", str(js)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "photographed twice" in r.stdout
    repeats = json.loads(js.read_text())["repeats"]
    assert set(repeats) == {"ict"} and len(repeats["ict"]) == 22
