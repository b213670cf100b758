"""Every count and size a user gives has a limit, checked before work, in one line naming the
option and the limit; no message of Python's or NumPy's own reaches the user (issue 29).

The runs go in-process through the command line's own entry point (``app.cli.main.main``); the
inputs are generated in the test (``tests/support/fuzz_options.py``), none stored.
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from app import limits
from app.cli.main import main
from tests.support import fuzz_options

SECONDS_BEFORE_WORK = 5.0     # a refusal comes before any work: well under this, even on a busy machine


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("limits")
    fuzz_options.write_inputs(folder)
    return {name: (argv, expected) for name, argv, expected in fuzz_options.cases(folder)}


@pytest.mark.parametrize("name", [name for name, _, _ in fuzz_options.cases(Path("FOLDER"))])
def test_a_value_out_of_its_limit_is_one_line_before_any_work(name, corpus, capfd, monkeypatch, tmp_path):
    monkeypatch.setenv("MIEN_STATE_DIR", str(tmp_path / "state"))
    argv, expected = corpus[name]
    start = time.perf_counter()
    code = main(argv)
    took = time.perf_counter() - start
    out, err = capfd.readouterr()
    lines = err.strip().splitlines()
    assert code == 2, (code, err[-400:])
    assert len(lines) == 1 and lines[0].startswith("mien: error: "), err[-400:]
    assert expected in lines[0], lines[0]
    raw = [fragment for fragment in fuzz_options.RAW_FRAGMENTS if fragment in err]
    assert raw == [], lines[0]
    assert len(lines[0]) <= 400, "a value of thousands of characters is not echoed whole"
    assert took < SECONDS_BEFORE_WORK, f"{name}: {took:.1f} s"
    assert not (tmp_path / "state" / "logs").exists(), "no internal error"


def test_the_limits_check_numbers_of_any_type_in_one_line():
    assert limits.whole_number("--n", " 12 ", 1, 20) == 12 and limits.whole_number("--n", 3.0, 1, 20) == 3
    for value in ("x", "1.5", "²", "1e3", "", True, None, 2.5, float("nan"), [1], 10 ** 5000, -(10 ** 30)):
        with pytest.raises(ValueError) as info:
            limits.whole_number("--n", value, 1, 20)
        message = str(info.value)
        assert message.startswith("--n must be a whole number between 1 and 20, got ") and len(message) < 120
    assert "a number of 5001 digits" in _message(limits.whole_number, "--n", 10 ** 5000, 1, 20)
    assert limits.number_in("--f", "0.5", 0, 1) == 0.5 and limits.number_in("--f", 1, 0, 1, above=True) == 1.0
    for value in ("nan", "inf", "-inf", "1e400", "x", None, True, float("nan"), 1.5, -0.1, 10 ** 400, "9" * 5000):
        assert _message(limits.number_in, "--f", value, 0, 1).startswith("--f must be between 0 and 1, got ")
    assert _message(limits.number_in, "--f", 0, 0, 1, above=True).startswith("--f must be above 0 and at most 1")


def _message(check, *args, **kwargs) -> str:
    with pytest.raises(ValueError) as info:
        check(*args, **kwargs)
    return str(info.value)


def test_a_simulated_archive_is_bounded_by_its_pairs():
    assert limits.check_simulated_pairs(80, 2, 6, 3) == 2880
    with pytest.raises(ValueError, match="is 180000 pairs; one archive holds at most"):
        limits.check_simulated_pairs(5000, 2, 6, 3)


def test_numpy_runtime_warnings_never_reach_the_terminal(capfd, monkeypatch, tmp_path):
    import app.cli.bench_cmd as bench_cmd

    monkeypatch.setenv("MIEN_STATE_DIR", str(tmp_path))

    def noisy(args):
        np.float64(1.0) / np.float64(0.0)                         # RuntimeWarning: divide by zero
        warnings.warn("a library's notice\nwith a second line", UserWarning)
        return 0

    monkeypatch.setattr(bench_cmd, "bench", noisy)
    with warnings.catch_warnings():
        assert main(["bench"]) == 0
    err = capfd.readouterr().err
    assert err == "mien: warning: a library's notice\n", err


def test_landmarks_on_one_line_divide_nothing_by_zero():
    from app.jobs.landmarks import sample_landmarks
    from app.sketch.details import head_region, head_region_box

    flat = sample_landmarks()[0].copy()
    flat[:, 1] = 200.0                                            # a wrong file: every point on one line
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        mask, fade = head_region(flat, (440, 400))
        assert np.isfinite(head_region_box(flat)).all() and np.isfinite(fade).all()


def test_an_svg_sketch_is_bounded_before_it_is_parsed(tmp_path):
    from app.sketch.svg_read import read_svg

    big = tmp_path / "big.svg"
    with open(big, "w") as fh:                                    # 16 MB: 8 s and 480 MB to read before
        fh.write('<svg xmlns="http://www.w3.org/2000/svg" width="400" height="440"><path d="M0 0 ')
        fh.write("L123.4 234.5 " * 1_250_000)
        fh.write('" stroke="black"/></svg>')
    start = time.perf_counter()
    with pytest.raises(ValueError, match=f"at most {limits.MAX_SVG_BYTES / 1e6:.1f} MB"):
        read_svg(big)
    assert time.perf_counter() - start < 0.5


def test_a_sketch_within_the_limits_reads_as_before(tmp_path):
    from app.sketch.svg_read import read_svg, svg_to_sketch

    body = "".join(f'<polyline points="{k} 1 {k + 5} 9" stroke="rgb(10%, 20, 30)"/>'
                   for k in range(limits.MAX_SVG_ELEMENTS - 10))
    sketch = svg_to_sketch(f'<svg xmlns="http://www.w3.org/2000/svg" width="400" height="440">{body}</svg>')
    assert len(sketch) == limits.MAX_SVG_ELEMENTS - 10 and sketch.size == (400, 440)
    assert np.allclose(sketch.strokes[0].colour, (0.1, 20 / 255, 30 / 255))
    path = tmp_path / "own.svg"
    path.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40"><path d="M0 0 '
                    + "L1 1 " * (limits.MAX_SVG_POINTS - 10) + '" stroke="black"/></svg>')
    assert sum(len(s.points) for s in read_svg(path).strokes) == limits.MAX_SVG_POINTS - 9


# -- what a photo takes decoded, and what its conversion takes (issue 29's prober) -------------------

def _png(image: np.ndarray) -> bytes:
    import cv2

    ok, data = cv2.imencode(".png", image)
    assert ok
    return data.tobytes()


@pytest.mark.parametrize("channels, dtype, depth", [(4, np.uint16, 8), (3, np.uint16, 6), (1, np.uint16, 2),
                                                     (4, np.uint8, 4), (3, np.uint8, 3), (1, np.uint8, 1)])
def test_a_photos_decoded_bytes_come_from_its_header(channels, dtype, depth, monkeypatch):
    """Pillow shows a 16-bit colour PNG as 8-bit RGB: its IHDR's bit depth counts. An 0.8 MB PNG
    of 9999 x 9999 16-bit RGBA took 7 GB and 25 s before it was refused for having no face."""
    from app import images

    pixels = np.full((30, 40, channels) if channels > 1 else (30, 40), 7, dtype)
    data = _png(pixels)
    assert images._header(data) == (1200, 1, depth)
    monkeypatch.setattr(images, "MAX_DECODED_BYTES", 1200 * depth - 1)
    monkeypatch.setattr("cv2.imdecode", lambda *args: pytest.fail("decoded before its size was checked"))
    with pytest.raises(ValueError, match=f"1200 pixels|0 million pixels of {depth} bytes"):
        images.decode_photo(data, "deep.png")


def test_a_deep_photo_is_converted_a_band_at_a_time(monkeypatch):
    import tracemalloc

    from app import images

    rng = np.random.default_rng(29)
    deep = rng.integers(0, 65536, (1000, 1000, 4), dtype=np.uint16)
    monkeypatch.setattr(images, "_BAND_PIXELS", 50_000)       # 20 bands
    tracemalloc.start()
    try:
        bgr = images.to_bgr_uint8(deep)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < bgr.nbytes + 8 * 2 ** 20, f"{peak / 2 ** 20:.0f} MB (a float64 copy of it all is 32 MB)"
    monkeypatch.setattr(images, "_BAND_PIXELS", 10 ** 9)      # the whole picture as one band: the same pixels
    np.testing.assert_array_equal(bgr, images.to_bgr_uint8(deep))
    monkeypatch.setattr(images, "_BAND_PIXELS", 7)
    floats = rng.random((5, 9, 3)).astype(np.float32)
    floats[0, 0] = np.nan
    for picture in (floats, floats * 200, deep[:5, :9, 0], deep[:5, :9]):
        small = images.to_bgr_uint8(picture)
        monkeypatch.setattr(images, "_BAND_PIXELS", 10 ** 9)
        np.testing.assert_array_equal(small, images.to_bgr_uint8(picture))
        monkeypatch.setattr(images, "_BAND_PIXELS", 7)


# -- evaluate: no repeated work, no option the user did not give -------------------------------------

def test_wild_drags_on_few_subjects_and_repeated_methods(tmp_path, capfd, monkeypatch):
    from app.cli.model_cmd import _methods
    from app.data.pairs import PairsArchive
    from app.jobs.landmarks import sample_landmarks

    assert _methods("tps,tps, tps") == ("tps",), "a method named twice is evaluated once"
    monkeypatch.setenv("MIEN_STATE_DIR", str(tmp_path / "state"))
    rng = np.random.default_rng(5)
    face = sample_landmarks()[0]
    labels = ["happy", "anger", "sadness", "surprise"]
    neutral = np.stack([face + rng.normal(0, 2, face.shape) for _ in range(3 * len(labels))])
    expression = neutral + rng.normal(0, 3, neutral.shape)
    archive = tmp_path / "three.npz"
    PairsArchive(neutral, expression, np.repeat(np.arange(3), len(labels)), np.tile(labels, 3), "face80").save(archive)
    code = main(["evaluate", "--pairs", str(archive), "--methods", "tps", "--wild", "4"])
    out, err = capfd.readouterr()
    assert code == 0, err                      # was: "--folds must be ... between 2 and 3", no --folds given
    assert "wild drags: 4" in out
