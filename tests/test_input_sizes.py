"""Sizes are checked from the headers before any decoding, and numbers too large for Python's
conversions are one line naming the file and the field (issue 29, part 3).  Every file here is
made in the test: a few bytes that claim gigabytes."""

from __future__ import annotations

import io
import json
import struct
import time
import tracemalloc
import zipfile
import zlib

import numpy as np
import pytest

from app.data.pairs import PairsArchive
from app.images import _header, decode_photo

GB3 = 3 * 2 ** 30


# -- .npz: the zip directory and the .npy header decide ---------------------------------
def _pairs_arrays(k: int = 3) -> dict:
    rng = np.random.default_rng(0)
    neutral = rng.uniform(0, 100, (k, 22, 2))
    return {"neutral": neutral, "expression": neutral + 1, "subject": np.array(["a", "b", "c"][:k]),
            "label": np.array(["happy"] * k), "layout": np.array("ar22")}


def _claim_size(path, member: str, inflated: int | None = None, packed: int | None = None) -> None:
    """Make the zip directory say ``member`` inflates to ``inflated`` bytes (or is ``packed``
    bytes compressed): its central and local headers patched, its data untouched."""
    data = bytearray(path.read_bytes())
    name = member.encode()
    for signature, size_at in ((b"PK\x01\x02", 20), (b"PK\x03\x04", 18)):
        at = data.find(signature)
        while at >= 0:
            name_at = at + (46 if signature == b"PK\x01\x02" else 30)
            if data[name_at:name_at + len(name)] == name:
                if packed is not None:
                    data[at + size_at:at + size_at + 4] = struct.pack("<I", packed)
                if inflated is not None:
                    data[at + size_at + 4:at + size_at + 8] = struct.pack("<I", inflated)
            at = data.find(signature, at + 4)
    path.write_bytes(bytes(data))


def _refused_quickly(load, path, *words: str) -> str:
    tracemalloc.start()
    start = time.perf_counter()
    with pytest.raises(ValueError) as info:
        load(path)
    took = time.perf_counter() - start
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    message = str(info.value)
    assert message.startswith(str(path)) and "\n" not in message, message
    assert all(word in message for word in words), message
    assert took < 1.0 and peak < 50 * 2 ** 20, (took, peak)
    return message


def test_a_member_whose_directory_claims_3_gb_is_refused_before_inflating(tmp_path):
    path = tmp_path / "bomb.npz"
    np.savez_compressed(path, **_pairs_arrays())
    _claim_size(path, "neutral.npy", inflated=GB3)
    _refused_quickly(PairsArchive.load, path, "'neutral'", "3072 MB")


def test_a_member_that_inflates_a_thousandfold_is_refused(tmp_path):
    path = tmp_path / "zeros.npz"
    arrays = _pairs_arrays()
    np.savez_compressed(path, **{**arrays, "neutral": np.zeros((40 << 20) // 8)})
    assert path.stat().st_size < 1 << 20
    _refused_quickly(PairsArchive.load, path, "'neutral'", "inflate")


def test_a_member_claiming_more_compressed_bytes_than_the_file_is_refused(tmp_path):
    path = tmp_path / "packed.npz"
    np.savez(path, **_pairs_arrays())
    _claim_size(path, "neutral.npy", packed=GB3, inflated=GB3 // 4)
    _refused_quickly(PairsArchive.load, path, "'neutral'", "more than the whole file")


def _npy(header_shape, payload: bytes, descr: str = "<f8") -> bytes:
    out = io.BytesIO()
    np.lib.format.write_array_header_1_0(out, {"descr": descr, "fortran_order": False, "shape": header_shape})
    return out.getvalue() + payload


def _zip_with(path, arrays: dict, raw: dict) -> None:
    np.savez(path, **arrays)
    with zipfile.ZipFile(path, "a") as z:
        for name, data in raw.items():
            z.writestr(name + ".npy", data)


@pytest.mark.parametrize("shape, words", [((10 ** 12,), ["'neutral'", "header says 8000000000000 bytes"]),
                                          ((-5, 22, 2), ["'neutral'", "negative"])])
def test_an_npy_header_claiming_a_huge_or_negative_shape_is_refused_without_allocating(tmp_path, shape, words):
    path = tmp_path / "header.npz"
    arrays = _pairs_arrays()
    del arrays["neutral"]
    _zip_with(path, arrays, {"neutral": _npy(shape, b"\0" * 8)})
    _refused_quickly(PairsArchive.load, path, *words)


def test_a_damaged_npy_header_and_pickled_objects_are_refused(tmp_path):
    arrays = _pairs_arrays()
    del arrays["neutral"]
    damaged = tmp_path / "damaged.npz"
    _zip_with(damaged, arrays, {"neutral": b"\x93NUMPY\x01\x00\x10\x00{'descr': oops}  "})
    _refused_quickly(PairsArchive.load, damaged, "'neutral'", "no .npy header")
    pickled = tmp_path / "pickled.npz"
    np.savez(pickled, **arrays, neutral=np.array([{"a": 1}, None], dtype=object))
    _refused_quickly(PairsArchive.load, pickled, "'neutral'", "Python objects")


def test_an_unused_member_is_never_read_however_large_it_claims_to_be(tmp_path, monkeypatch):
    from app.asm.landmarker import Landmarker, default_model_path

    pairs = tmp_path / "pairs.npz"
    np.savez_compressed(pairs, **_pairs_arrays(), unused=np.zeros(1000))
    _claim_size(pairs, "unused.npy", inflated=GB3)
    with np.load(default_model_path()) as z:
        model = {k: z[k] for k in z.files}
    landmarker = tmp_path / "landmarker.npz"
    np.savez_compressed(landmarker, **model, unused=np.zeros(1000))
    _claim_size(landmarker, "unused.npy", inflated=GB3)
    opened = []
    original = zipfile.ZipFile.open
    monkeypatch.setattr(zipfile.ZipFile, "open", lambda self, name, *a, **k: opened.append(
        getattr(name, "filename", name)) or original(self, name, *a, **k))
    assert len(PairsArchive.load(pairs)) == 3
    start = time.perf_counter()
    assert Landmarker.load(landmarker).schedule == ((2, 3), (1, 4), (0, 4))
    assert time.perf_counter() - start < 1.0
    assert "neutral.npy" in opened and "local_weights.npy" in opened and "unused.npy" not in opened


def test_an_archive_of_too_many_members_is_refused(tmp_path):
    from app.limits import MAX_NPZ_MEMBERS

    path = tmp_path / "many.npz"
    np.savez(path, **_pairs_arrays())
    with zipfile.ZipFile(path, "a") as z:
        for k in range(MAX_NPZ_MEMBERS):
            z.writestr(f"m{k}.npy", b"")
    with pytest.raises(ValueError, match=f"over {MAX_NPZ_MEMBERS} arrays"):
        PairsArchive.load(path)


def test_arrays_read_by_the_checked_reader_equal_numpys(tmp_path):
    from app.npz import open_npz

    arrays = {"a": np.arange(12.0).reshape(3, 4), "f": np.asfortranarray(np.arange(6).reshape(2, 3)),
              "t": np.array("text"), "e": np.zeros((0, 3)), "u": np.array(["ab", "c"])}
    path = tmp_path / "any.npz"
    np.savez_compressed(path, **arrays)
    with open_npz(path, "test archive") as data:
        for name, value in arrays.items():
            got = data[name]
            assert got.dtype == value.dtype and got.shape == value.shape and np.array_equal(got, value)
        assert data["a"].flags.writeable


# -- photos: the header alone decides ------------------------------------------------------
def _png_chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def _decodings(monkeypatch) -> list:
    """Every decoding of pixels from here on (OpenCV's or Pillow's), recorded: Pillow's own
    callers catch what a raising stand-in would raise."""
    import cv2
    from PIL import ImageFile

    calls = []
    monkeypatch.setattr(cv2, "imdecode", lambda *args, **kwargs: calls.append("cv2") or None)
    monkeypatch.setattr(ImageFile.ImageFile, "load", lambda self: calls.append("Pillow"))
    return calls


def _encoded(ext: str, image=None) -> bytes:
    import cv2

    image = np.random.default_rng(1).integers(0, 255, (40, 30, 3), dtype=np.uint8) if image is None else image
    ok, buf = cv2.imencode(ext, image)
    assert ok
    return buf.tobytes()


def _huge_png() -> bytes:
    ihdr = struct.pack(">IIBBBBB", 16777216, 16777216, 8, 2, 0, 0, 0)
    idat = zlib.compress(b"\0" * 1000)
    return b"\x89PNG\r\n\x1a\n" + _png_chunk(b"IHDR", ihdr) + _png_chunk(b"IDAT", idat) + _png_chunk(b"IEND", b"")


def _huge_jpeg() -> bytes:
    data = bytearray(_encoded(".jpg"))
    at = data.find(b"\xff\xc0")
    data[at + 5:at + 9] = struct.pack(">HH", 60000, 60000)
    return bytes(data)


def _huge_bmp() -> bytes:
    data = bytearray(_encoded(".bmp"))
    data[18:26] = struct.pack("<ii", 50000, 50000)
    return bytes(data)


def _huge_gif() -> bytes:
    data = bytearray(_encoded(".gif"))
    data[6:10] = struct.pack("<HH", 65000, 65000)
    at = data.find(b"\x2c")                                    # the image descriptor
    data[at + 5:at + 9] = struct.pack("<HH", 65000, 65000)
    return bytes(data)


@pytest.mark.parametrize("make", [_huge_png, _huge_jpeg, _huge_bmp, _huge_gif], ids=lambda f: f.__name__[6:])
def test_a_picture_declaring_billions_of_pixels_is_refused_from_its_header(make, monkeypatch):
    data = make()
    decodings = _decodings(monkeypatch)
    start = time.perf_counter()
    with pytest.raises(ValueError, match="million pixels"):
        decode_photo(data, "huge")
    assert time.perf_counter() - start < 0.5
    assert decodings == []


def test_the_huge_png_is_one_line_from_the_command_line(tmp_path, capsys):
    from app.cli.main import main

    photo = tmp_path / "huge.png"
    photo.write_bytes(_huge_png())
    assert main(["landmark", str(photo), "-o", str(tmp_path / "x.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "million pixels" in err[0] and str(photo) in err[0]


@pytest.mark.parametrize("ext", [".png", ".jpg", ".webp", ".bmp", ".tif", ".gif", ".ppm", ".ras"])
def test_every_format_the_decoder_reads_is_sized_from_its_header(ext, monkeypatch):
    data = _encoded(ext)
    assert decode_photo(data, f"photo{ext}").shape == (40, 30, 3)
    decodings = _decodings(monkeypatch)
    assert _header(data)[:2] == (40 * 30, 1)
    assert decodings == []


@pytest.mark.parametrize("ext", [".hdr", ".pfm"])
def test_a_format_whose_header_gives_no_size_is_not_decoded(ext, monkeypatch):
    data = _encoded(ext, np.random.default_rng(2).random((40, 30, 3)).astype(np.float32))
    decodings = _decodings(monkeypatch)
    with pytest.raises(ValueError, match="not a readable image"):
        decode_photo(data, f"photo{ext}")
    assert decodings == []


def test_a_pngs_orientation_after_its_pixels_is_read_without_decoding(monkeypatch):
    import cv2
    from PIL import Image

    image = np.zeros((40, 30, 3), np.uint8)
    image[:5, :5] = 255                                          # a white top-left corner
    png = _encoded(".png", image)
    exif = Image.Exif()
    exif[0x0112] = 6                                              # turn 90 degrees clockwise
    end = png.rindex(b"IEND") - 4
    turned = png[:end] + _png_chunk(b"eXIf", exif.tobytes()) + png[end:]
    decodings = _decodings(monkeypatch)
    assert _header(turned)[:2] == (1200, 6)
    assert decodings == []
    monkeypatch.undo()
    upright = decode_photo(turned, "turned.png")
    np.testing.assert_array_equal(upright, cv2.rotate(image, cv2.ROTATE_90_CLOCKWISE))


# -- numbers too large: one line naming the file and the field -------------------------------
def _session(tmp_path, change, raw: tuple[str, str] | None = None):
    from tests.support.fuzz_corpus import _session_doc

    doc = _session_doc("photo.png")
    change(doc)
    text = json.dumps(doc)
    if raw:
        text = text.replace(*raw, 1)
    path = tmp_path / "s.mien.json"
    path.write_text(text)
    return path


SESSION_CASES = {
    "a_duration_of_400_digits": (lambda d: d["keyframes"][0].__setitem__("duration", 10 ** 400), None, "'duration'"),
    "a_duration_of_5000_digits": (lambda d: None, ('"duration": 0.2', '"duration": ' + "9" * 5000), "'duration'"),
    "a_duration_of_1e400": (lambda d: None, ('"duration": 0.2', '"duration": 1e400'), "'duration'"),
    "a_frame_rate_of_400_digits": (lambda d: d["settings"].__setitem__("export_fps", 10 ** 400), None,
                                   "'export_fps'"),
    "a_frame_size_of_1e400": (lambda d: None, ('"export_size": 32', '"export_size": 1e400'), "'export_size'"),
    "an_intensity_of_400_digits": (lambda d: d["keyframes"][1]["preset"].__setitem__("intensity", 10 ** 400),
                                   None, "'intensity'"),
    "a_landmark_index_of_400_digits": (lambda d: d["keyframes"][0]["controls"][0].__setitem__("index", 10 ** 400),
                                       None, "'index'"),
    "a_width_of_5000_digits": (lambda d: None, ('"width": 200', '"width": ' + "9" * 5000), "'width'"),
    "a_coordinate_of_5000_digits": (lambda d: d["landmarks"]["neutral"][3].__setitem__(0, 7),
                                    ("[7, ", "[" + "7" * 5000 + ", "), "landmarks.neutral"),
}


@pytest.mark.parametrize("case", sorted(SESSION_CASES))
def test_a_session_with_a_number_too_large_is_one_line_naming_the_field(case, tmp_path):
    from app.document.session import read_session

    change, raw, field = SESSION_CASES[case]
    path = _session(tmp_path, change, raw)
    with pytest.raises(ValueError) as info:
        read_session(path)
    message = str(info.value)
    assert message.startswith(str(path)) and field in message and len(message) < 300, message


@pytest.mark.parametrize("name, text, field", [
    ("digits.json", '{"points": [[' + "9" * 5000 + ', 1]]}', "coordinates"),
    ("inf.json", '{"points": [[1e400, 1]]}', "coordinates"),
    ("version.json", '{"version": ' + "1" * 400 + ', "points": [[1, 2]]}', "'version'"),
    ("digits.pts", "version: 1\nn_points: " + "9" * 5000 + "\n{\n1 2\n}\n", "'n_points'"),
    ("inf.pts", "version: 1\nn_points: 1\n{\n1e999 2\n}\n", "coordinates"),
])
def test_a_shape_file_with_a_number_too_large_is_one_line(tmp_path, name, text, field):
    from app.data.shapes_io import read_shape

    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        read_shape(path)
    message = str(info.value)
    assert message.startswith(str(path)) and field in message and len(message) < 200, message


def _with(arrays: dict, **changes) -> dict:
    return {**arrays, **changes}


PAIRS_CASES = {
    "a_coordinate_of_1e300": (lambda a: _with(a, neutral=np.full_like(a["neutral"], 1e300)), "neutral"),
    "an_infinite_coordinate": (lambda a: _with(a, expression=np.full_like(a["neutral"], np.inf)), "expression"),
    "an_infinite_intensity": (lambda a: _with(a, intensity=np.array([1.0, np.inf, 1.0])), "intensity"),
    "an_intensity_as_text": (lambda a: _with(a, intensity=np.array(["x", "y", "z"])), "intensity"),
    "infinite_action_unit_numbers": (lambda a: _with(a, action_units=np.zeros((3, 2)),
                                                     action_unit_numbers=np.array([np.inf, 1])), "action_unit_numbers"),
    "action_unit_numbers_of_2_to_the_63": (lambda a: _with(a, action_units=np.zeros((3, 2)),
                                                           action_unit_numbers=np.array([2 ** 63, 1], np.uint64)),
                                           "action_unit_numbers"),
    "an_action_unit_of_1e300": (lambda a: _with(a, action_units=np.full((3, 2), 1e300),
                                                action_unit_numbers=np.array([12, 6])), "action_units"),
}


@pytest.mark.parametrize("case", sorted(PAIRS_CASES))
def test_a_pairs_archive_with_huge_or_infinite_numbers_is_one_line_naming_the_field(case, tmp_path):
    change, field = PAIRS_CASES[case]
    path = tmp_path / "pairs.npz"
    np.savez(path, **change(_pairs_arrays()))
    with pytest.raises(ValueError) as info:
        PairsArchive.load(path)
    message = str(info.value)
    assert message.startswith(str(path)) and field in message and "\n" not in message, message
