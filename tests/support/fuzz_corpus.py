"""A deterministic corpus of broken inputs: mutated photos, sessions, shape files and archives.

``cases(folder)`` writes the inputs into ``folder`` and returns ``(name, argv)`` pairs for
``app.cli.main.main``; the same seed gives the same corpus on every machine.  Kept small
enough for ``make test`` (a few hundred runs in-process).
"""

from __future__ import annotations

import json
import struct
import zlib
from pathlib import Path

import numpy as np

SEED = 19


def _png_chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def _base_photos(folder: Path) -> dict[str, bytes]:
    """Valid small photos in the formats and depths users bring."""
    import cv2

    from app.paths import sample_photo

    photo = cv2.resize(cv2.imread(str(sample_photo())), (200, 220), interpolation=cv2.INTER_AREA)
    grey = cv2.cvtColor(photo, cv2.COLOR_BGR2GRAY)
    rgba = np.dstack([photo, np.full(photo.shape[:2], 128, np.uint8)])
    out = {}
    for name, image, ext in (("jpeg", photo, ".jpg"), ("png", photo, ".png"), ("grey", grey, ".png"),
                             ("rgba", rgba, ".png"), ("deep", (photo.astype(np.uint16) * 257), ".png"),
                             ("bmp", photo, ".bmp"), ("webp", photo, ".webp"), ("tiny", photo[:1, :1], ".png")):
        ok, buf = cv2.imencode(ext, image)
        assert ok
        out[name + ext] = buf.tobytes()
    return out


def _mutations(data: bytes, rng: np.random.Generator, n: int) -> list[bytes]:
    out = []
    for k in range(n):
        b = bytearray(data)
        kind = k % 5
        if kind == 0:                                  # truncated
            b = b[: int(len(b) * rng.uniform(0.05, 0.95))]
        elif kind == 1:                                # bytes flipped anywhere
            for i in rng.integers(0, len(b), int(rng.integers(1, 40))):
                b[i] ^= int(rng.integers(1, 256))
        elif kind == 2:                                # a run zeroed
            start = int(rng.integers(0, len(b)))
            b[start:start + int(rng.integers(1, 400))] = bytes(min(400, len(b) - start))
        elif kind == 3:                                # the header damaged
            for i in rng.integers(0, min(64, len(b)), 4):
                b[i] = int(rng.integers(0, 256))
        else:                                          # garbage appended, then a byte flipped
            b += rng.integers(0, 256, int(rng.integers(1, 2000)), dtype=np.uint8).tobytes()
            b[int(rng.integers(0, len(b)))] ^= 0xFF
        out.append(bytes(b))
    return out


def _odd_photos() -> dict[str, bytes]:
    huge = _png_chunk(b"IHDR", struct.pack(">IIBBBBB", 70000, 70000, 8, 2, 0, 0, 0))
    return {"empty.png": b"", "one_byte.jpg": b"\xff", "text.png": b"not a picture at all\n",
            "bomb.png": b"\x89PNG\r\n\x1a\n" + huge + _png_chunk(b"IEND", b"")}


def _session_doc(photo_name: str) -> dict:
    from app.jobs.landmarks import sample_landmarks

    neutral = (sample_landmarks()[0] * 0.5).round(2).tolist()        # the 200 x 220 copy
    face = {"index": 60, "position": [neutral[60][0] - 3, neutral[60][1] - 2], "track": []}
    return {"format": "mien-session", "format_version": 1,
            "photo": {"path": photo_name, "sha256": "0" * 64, "width": 200, "height": 220},
            "layout": "face80", "landmarks": {"source": "fuzz", "neutral": neutral},
            "keyframes": [{"name": "a", "duration": 0.2, "method": "map-mp", "preset": None,
                           "controls": [face], "face": neutral},
                          {"name": "b", "duration": 0.2, "method": "map-mp",
                           "preset": {"label": "happy", "intensity": 1.0}, "controls": [], "face": neutral}],
            "settings": {"export_fps": 10.0, "export_size": 32}}


def _session_mutations(doc: dict, rng: np.random.Generator, n: int) -> list[str]:
    texts = []
    for k in range(n):
        d = json.loads(json.dumps(doc))
        kind = k % 12
        if kind == 0:
            d["landmarks"]["neutral"][int(rng.integers(80))][0] = int("9" * int(rng.integers(30, 400)))
        elif kind == 1:
            d["keyframes"][0]["controls"][0]["position"] = [1e300, -1e300]
        elif kind == 2:
            d["photo"]["path"] = "/" + "/".join(["..", "etc", "passwd"] * 3)
        elif kind == 3:
            d["photo"]["path"] = "\x1b[31mred\x1b[0m.png"
        elif kind == 4:
            d["format_version"] = [1]
        elif kind == 5:
            d["keyframes"] = "many"
        elif kind == 6 and (k // 12) % 2:                              # a version-2 mix
            d["format_version"] = 2
            d["keyframes"][1]["mix"] = [{"label": str(rng.choice(["happy", "fear", "au12", "x"])),
                                         "weight": float(rng.uniform(-3, 3))} for _ in range(int(rng.integers(0, 4)))]
        elif kind == 6:                                                # a version-1 preset
            d["keyframes"][1]["preset"]["intensity"] = float(rng.uniform(-50, 50))
        elif kind == 7:
            d["settings"]["export_size"] = int(rng.choice([0, 3, 99999, -5]))
        elif kind == 8:
            d["landmarks"]["neutral"] = d["landmarks"]["neutral"][: int(rng.integers(0, 79))]
        elif kind == 9:
            d["keyframes"][0]["duration"] = float(rng.choice([0.0, -1.0, 1e9]))
        elif kind == 10:
            d["photo"]["width"] = int(rng.choice([0, -1, 10 ** 12]))
        else:
            del d[str(rng.choice(["photo", "landmarks", "format"]))]
        texts.append(json.dumps(d))
    texts.append("[" * 100000 + "]" * 100000)                         # nested too deeply
    texts.append("\ufeff" + json.dumps(doc))                          # a byte-order mark
    texts.append(json.dumps(doc)[: len(json.dumps(doc)) // 2])        # cut in half
    return texts


def _shape_files(rng: np.random.Generator) -> dict[str, str]:
    from app.jobs.landmarks import sample_landmarks

    pts = (sample_landmarks()[0] * 0.5).round(2)
    out = {"ok.face80.json": json.dumps({"format": "mien-shape", "version": 1, "layout": "face80",
                                         "points": pts.tolist()})}
    out["huge.json"] = json.dumps({"points": [[int("7" * 300), 1]] * 80})
    out["nan.json"] = json.dumps({"points": [[float("nan"), 1]] * 80}).replace("NaN", "NaN")
    out["deep.json"] = "[" * 50000 + "]" * 50000
    out["short.pts"] = "version: 1\nn_points: 80\n{\n1 2\n}\n"
    out["words.pts"] = "version: 1\nn_points: 2\n{\na b\nc d\n}\n"
    out["list_version.json"] = json.dumps({"format": "mien-shape", "version": [1], "points": pts.tolist()})
    for k in range(8):
        text = out["ok.face80.json"]
        i = int(rng.integers(0, len(text)))
        out[f"cut{k}.json"] = text[:i]
    return out


def _archives(folder: Path, rng: np.random.Generator) -> list[Path]:
    paths = []
    empty = folder / "empty.npz"
    np.savez(empty, neutral=np.zeros((0, 80, 2)), expression=np.zeros((0, 80, 2)), subject=np.zeros(0, int),
             label=np.array([], dtype="<U5"), layout=np.array("face80"), format_version=np.array(1))
    paths.append(empty)
    listed = folder / "listed.npz"
    np.savez(listed, neutral=np.zeros((3, 80, 2)), expression=np.zeros((3, 80, 2)), subject=np.arange(3),
             label=np.array(["happy"] * 3), layout=np.array("face80"), format_version=np.array([1, 2]))
    paths.append(listed)
    good = listed.read_bytes()
    for k in range(6):
        b = bytearray(good)
        for i in rng.integers(0, len(b), 20):
            b[i] ^= 0x5A
        p = folder / f"flipped{k}.npz"
        p.write_bytes(bytes(b))
        paths.append(p)
    return paths


def cases(folder: Path, photo_mutations: int = 12) -> list[tuple[str, list[str]]]:
    """Write the corpus into ``folder``; the commands to run on it."""
    rng = np.random.default_rng(SEED)
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / "out"
    out.mkdir()
    runs = []
    photos = {}
    for name, data in list(_base_photos(folder).items()):
        photos[name] = data
        for k, mutated in enumerate(_mutations(data, rng, photo_mutations)):
            photos[f"m{k}_{name}"] = mutated
    photos.update(_odd_photos())
    for k, (name, data) in enumerate(sorted(photos.items())):
        path = folder / name
        path.write_bytes(data)
        runs.append((f"landmark {name}", ["landmark", str(path), "-o", str(out / f"{k}.json")]))
        if k % 6 == 0:
            runs.append((f"animate {name}", ["animate", str(path), "--expression", "happy", "--frames", "2",
                                             "--size", "32", "-o", str(out / f"{k}.gif")]))
        if k % 6 == 3:
            runs.append((f"sketch {name}", ["sketch", str(path), "--size", "64", "-o", str(out / f"{k}.svg")]))
    (folder / "photo.png").write_bytes(photos["png.png"])
    for k, text in enumerate(_session_mutations(_session_doc("photo.png"), rng, 48)):
        path = folder / f"s{k}.mien.json"
        path.write_text(text, encoding="utf-8")
        runs.append((f"session {k}", ["animate", "--session", str(path), "-o", str(out / f"s{k}.gif")]))
    for name, text in _shape_files(rng).items():
        path = folder / name
        path.write_text(text, encoding="utf-8")
        runs.append((f"shape {name}", ["animate", str(folder / "photo.png"), "--landmarks", str(path),
                                       "--expression", "sadness", "--frames", "2", "--size", "32",
                                       "-o", str(out / f"{name}.gif")]))
    for path in _archives(folder, rng):
        runs.append((f"show {path.name}", ["data", "show", str(path), "-o", str(out / f"{path.stem}.png")]))
        runs.append((f"evaluate {path.name}", ["evaluate", "--pairs", str(path), "--methods", "tps"]))
        runs.append((f"model {path.name}", ["model", "info", str(path)]))
    from tests.support import fuzz_options                   # every count and size out of its limit, SVG sketches

    fuzz_options.write_inputs(folder / "options")
    runs += [(f"option {name}", argv) for name, argv, _ in fuzz_options.cases(folder / "options")]
    return runs
