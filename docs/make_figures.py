"""Regenerate the documentation pictures in docs/img/ (``.venv/bin/python docs/make_figures.py [NAME ...]``).

Every picture is drawn from the project's own code and shipped models; pictures
that need ../shared/data draw only landmark geometry (the photos there may not
be reproduced) and are skipped when the folder is absent.  The one exception,
``renders_vs_helen`` (3-D renders beside HELEN photos, to judge the renders by),
is drawn only when named and written to /tmp/w, never into the repository.
"""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np

from app.atomic import atomic_path
from app.landmarks import convert, get_layout
from app.landmarks.draw import COMPONENT_COLOURS, draw_shape

IMG = Path(__file__).resolve().parent / "img"
GREY = (170, 170, 170)


def _save(name: str, image: np.ndarray, params=()) -> None:
    IMG.mkdir(exist_ok=True)
    with atomic_path(IMG / name) as tmp:
        cv2.imwrite(str(tmp), image, list(params))
    print(f"wrote docs/img/{name}")


def _place(shapes, size=(300, 300), margin=0.1):
    """Similarity framing every shape in ``shapes`` into a tile of ``size`` (w, h)."""
    pts = np.vstack(shapes)
    lo, hi = pts.min(0), pts.max(0)
    scale = min(size[0], size[1]) * (1 - 2 * margin) / max((hi - lo).max(), 1e-9)
    centre = 0.5 * (lo + hi)
    return lambda p: (np.asarray(p) - centre) * scale + np.array(size) / 2


def _label(img, text, pos=(8, 20), scale=0.5):
    cv2.putText(img, text, pos, cv2.FONT_HERSHEY_SIMPLEX, scale, (30, 30, 30), 1, cv2.LINE_AA)


def _tile(size=(300, 300)):
    return np.full((size[1], size[0], 3), 255, np.uint8)


def _squares(img, points, colour=(0, 0, 200), half=4):
    for x, y in np.round(points).astype(int):
        cv2.rectangle(img, (x - half, y - half), (x + half, y + half), colour, 2, cv2.LINE_AA)


# -- issue 2: layouts and the simulated database ---------------------------------------------

def face80():
    from app.animation import default_model

    lay = get_layout("face80")
    mean = default_model().mean_neutral()
    w, h = 900, 1000
    to = _place([mean], (w, h), margin=0.08)
    img = draw_shape(_tile((w, h)), to(mean), lay, radius=4, thickness=2)
    for i, (x, y) in enumerate(to(mean)):
        cv2.putText(img, str(i), (int(x) + 5, int(y) - 5), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (0, 0, 0), 1,
                    cv2.LINE_AA)
    for k, (comp, idx) in enumerate(lay.components.items()):
        y = 30 + 24 * k
        cv2.rectangle(img, (20, y - 12), (36, y + 4), COMPONENT_COLOURS[comp], -1)
        _label(img, f"{comp}  {min(idx)}-{max(idx)}", (44, y + 2), 0.5)
    for i in lay.control_set("paper15"):
        x, y = to(mean)[i]
        cv2.rectangle(img, (int(x) - 8, int(y) - 8), (int(x) + 8, int(y) + 8), (0, 0, 200), 1, cv2.LINE_AA)
    _label(img, "squares: the paper15 control set", (20, h - 20), 0.5)
    _save("face80.png", img)


def simulated_grid():
    from app.data.figures import people_by_expression_grid
    from app.data.simulate.generator import simulate_database

    pairs = simulate_database(people=5, seed=0, intensities=(1.0,))
    _save("simulated_grid.png", people_by_expression_grid(pairs, people=5))


def motion_modes():
    """The paper's Fig. 2: the first three modes of the whole-face motion prior at -3, 0, +3 s.d."""
    from app.animation import default_model

    model = default_model()
    root = model.nodes_[model.layout_.root]
    lay = model.layout_
    x0 = root.mean_neutral
    tiles = []
    for mode in range(3):
        row = []
        sd = np.sqrt(root.motion.eigenvalues_[mode])
        for k in (-3.0, 0.0, 3.0):
            face = x0 + (root.motion.mean_ + k * sd * root.motion.components_[:, mode]).reshape(-1, 2)
            to = _place([x0], (260, 280), margin=0.12)
            t = draw_shape(_tile((260, 280)), to(x0), lay, colour=GREY, radius=0.8)
            t = draw_shape(t, to(face), lay, radius=1.4)
            _label(t, f"mode {mode + 1}, {k:+.0f} s.d." if k else f"mode {mode + 1}, mean motion")
            row.append(t)
        tiles.append(np.hstack(row))
    _save("motion_modes.png", np.vstack(tiles))


def conversions():
    """iBUG-68 and MUCT-76 annotations (dots) with the face80 shapes converted from them (curves)."""
    from app.data.readers import read_muct_csv, read_photo_folder
    from app.paths import shared_data_dir

    root = shared_data_dir()
    if not root.exists():
        print("skipped conversions.png: ../shared/data is absent")
        return
    tiles = []
    items = read_photo_folder(root / "ibug68-helen-train", 68)
    for _, shape in items[:3]:
        f80 = convert(shape, "ibug68", "face80")
        to = _place([shape, f80])
        t = draw_shape(_tile(), to(f80), "face80", radius=0, thickness=1)
        t = draw_shape(t, to(shape), "ibug68", colour=(0, 0, 0), radius=1.6, curves=False)
        _label(t, "iBUG-68 (dots) -> face80")
        tiles.append(t)
    names, shapes, available = read_muct_csv(root / "muct76" / "muct76-opencv-derived.csv")
    for k in np.nonzero(available.all(1))[0][:3]:
        f80 = convert(shapes[k], "muct76", "face80")
        to = _place([shapes[k], f80])
        t = draw_shape(_tile(), to(f80), "face80", radius=0, thickness=1)
        t = draw_shape(t, to(shapes[k]), "muct76", colour=(0, 0, 0), radius=1.6, curves=False)
        _label(t, "MUCT-76 (dots) -> face80")
        tiles.append(t)
    _save("conversions.png", np.vstack([np.hstack(tiles[:3]), np.hstack(tiles[3:])]))


# -- issue 3: the expression model -------------------------------------------------------------

def _held_out(people=6):
    from app.animation.normalization import align_expressions
    from app.data.simulate.generator import simulate_database

    pairs = simulate_database(people=people, seed=1, intensities=(1.0,))
    return pairs, align_expressions(pairs.neutral, pairs.expression, get_layout("face80"))


def fig5():
    """Neutral, controls, ours (map-mp), HPCA (hpca-mp), ground truth on held-out faces."""
    from app.animation import default_model

    model = default_model()
    lay = get_layout("face80")
    pairs, truth = _held_out()
    controls = lay.control_set("paper15")
    rows = []
    for k in (0, 9, 17, 29):
        drags = {int(i): truth[k, i] for i in controls}
        ours = model.propagate(pairs.neutral[k], drags)
        hpca = model.propagate(pairs.neutral[k], drags, method="hpca-mp")
        to = _place([pairs.neutral[k], truth[k]])
        cols = []
        for name, face in (("neutral", pairs.neutral[k]), ("controls", None), ("ours (map-mp)", ours),
                           ("HPCA (hpca-mp)", hpca), ("ground truth", truth[k])):
            t = _tile()
            if face is None:
                t = draw_shape(t, to(pairs.neutral[k]), lay, colour=GREY, radius=0.8)
                _squares(t, to(truth[k][controls]))
            else:
                if name != "neutral":
                    t = draw_shape(t, to(truth[k]), lay, colour=(200, 200, 200), radius=0, thickness=1)
                t = draw_shape(t, to(face), lay, radius=1.2)
                if name not in ("neutral", "ground truth"):
                    _squares(t, to(truth[k][controls]), half=3)
            _label(t, f"{name}" + (f" ({pairs.label[k]})" if name == "neutral" else ""))
            cols.append(t)
        rows.append(np.hstack(cols))
    _save("fig5_ours_vs_hpca.png", np.vstack(rows))


def fig6():
    """Unnatural drags without and with the shape prior, and the closest natural face."""
    from app.animation import default_model
    from app.animation.evaluation import wild_drag

    model = default_model()
    lay = get_layout("face80")
    pairs, _ = _held_out()
    rng = np.random.default_rng(4)
    rows, seen = [], set()
    while len(rows) < 4:
        k = int(rng.integers(len(pairs)))
        kind, drags = wild_drag(pairs.neutral[k], lay, rng)
        if kind in seen or kind == "fling":
            continue
        seen.add(kind)
        x0 = pairs.neutral[k]
        idx = np.array(sorted(drags))
        targets = np.array([drags[i] for i in idx])
        faces = (("drag: " + kind.replace("_", " "), None),
                 ("no shape prior", model.propagate(x0, drags, method="no-shape-prior")),
                 ("with shape prior (raw MAP)", model.propagate(x0, drags, natural=False)),
                 ("ours: closest natural", model.propagate(x0, drags)))
        to = _place([x0, targets])
        cols = []
        for name, face in faces:
            t = draw_shape(_tile(), to(x0), lay, colour=GREY, radius=0.8)
            if face is not None:
                t = draw_shape(t, to(face), lay, radius=1.2)
            _squares(t, to(targets))
            _label(t, name, scale=0.45)
            cols.append(t)
        rows.append(np.hstack(cols))
    _save("fig6_shape_prior.png", np.vstack(rows))


def identity():
    """Eq. 17 read-out vs identity kept: one mouth corner dragged up on two held-out people."""
    from app.animation import default_model

    model = default_model()
    lay = get_layout("face80")
    pairs, _ = _held_out()
    cols = []
    for k in (0, 12):
        x0 = pairs.neutral[k]
        up = np.array([0.0, -1.0]) * np.linalg.norm(x0[31] - x0[44])
        drags = {60: x0[60] + 0.08 * up, 66: x0[66] + 0.08 * up}
        to = _place([x0])
        for name, face in (("Eq. 17: X_E* = m_E + Phi_E b_E",
                            model.propagate(x0, drags, read_out="shape", keep_identity=False, natural=False)),
                           ("identity kept (ours)", model.propagate(x0, drags))):
            t = draw_shape(_tile(), to(x0), lay, colour=GREY, radius=0.8)
            t = draw_shape(t, to(face), lay, radius=1.2)
            drift = np.linalg.norm(np.delete(face - x0, [60, 66], axis=0), axis=1)
            _label(t, name, scale=0.42)
            _label(t, f"upper-face drift {np.mean(drift[15:49]) / np.linalg.norm(x0[31] - x0[44]):.3f} IOD",
                   (8, 290), 0.42)
            cols.append(t)
    _save("identity_kept.png", np.hstack(cols))


# -- issue 4: the landmarker ------------------------------------------------------------------

def landmarker_overlay():
    """The shipped landmarker on the bundled photos and on rendered simulated faces it never saw."""
    from app.asm import Landmarker
    from app.data.simulate.render import render_face
    from app.paths import assets_dir

    lm = Landmarker.default()
    photos = [cv2.imread(str(p)) for p in sorted((assets_dir() / "samples").glob("*.png"))]
    rng = np.random.default_rng(2024)   # not the training seed: these renders are new faces
    renders = [(render_face(rng, eye_corner_px=float(rng.uniform(90, 130))).image, "2-D render") for _ in range(2)]
    from app.data.simulate.ict.basis import full_kit_path

    if full_kit_path().is_file():        # the 3-D renderer needs the full kit (../shared)
        from app.data.simulate.render3d.photo import render_head

        renders += [(render_head(rng, eye_corner_px=float(rng.uniform(90, 130))).image, "3-D render") for _ in range(2)]
    tiles = []
    for image, caption in [(p, "sample photo") for p in photos] + renders:
        fit = lm.fit(image)
        drawn = draw_shape(image, fit.points, "face80", radius=2.0, thickness=1)
        x, y, w, h = (int(v) for v in fit.box)
        cv2.rectangle(drawn, (x, y), (x + w, y + h), GREY, 1, cv2.LINE_AA)
        c = fit.points.mean(0)
        half = 0.95 * float(np.ptp(fit.points, axis=0).max())
        x0, y0 = (int(max(0, v)) for v in c - half)
        crop = drawn[y0:int(c[1] + half), x0:int(c[0] + half)]
        tile = cv2.resize(crop, (300, 300), interpolation=cv2.INTER_AREA)
        cv2.rectangle(tile, (0, 0), (300, 26), (255, 255, 255), -1)
        _label(tile, f"{caption}, quality {fit.quality:.2f}")
        tiles.append(tile)
    while len(tiles) % 3:
        tiles.append(_tile())
    _save("landmarker_overlay.png", np.vstack([np.hstack(tiles[k:k + 3]) for k in range(0, len(tiles), 3)]))


ASM_EVAL = Path(__file__).resolve().parent.parent / "out" / "asm-eval"
ASM_LABELS = {"1-default": "shipped model (simulated only)", "2-real-5fold": "trained on HELEN (5-fold CV)",
              "3-2d-renders-previous": "shipped model before, 2-D renders only",
              "3-haar-previous": "shipped model of the Haar-detector era"}


def landmarker_ced():
    """Cumulative error distribution of the landmarker runs in out/asm-eval/*.json (written by the
    `mien asm evaluate ... --json` commands of docs/benchmarks.md); skipped when there are none."""
    import json

    runs = sorted(ASM_EVAL.glob("*.json"))
    if not runs:
        print(f"landmarker_ced: no evaluations in {ASM_EVAL}; skipped")
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    grid = np.linspace(0, 0.25, 251)
    for k, path in enumerate(runs):
        doc = json.loads(path.read_text())
        n = doc["summary"]["faces"]     # failures count as never reaching any error
        errors = np.array([f["error"] for f in doc["faces"]])
        label = ASM_LABELS.get(path.stem, path.stem)
        ax.plot(grid, [(errors <= g).sum() / n for g in grid], label=f"{label} (mean {errors.mean():.3f})")
        if k == 0:
            starts = np.array([f["start_error"] for f in doc["faces"]])
            ax.plot(grid, [(starts <= g).sum() / n for g in grid], "--", color="grey",
                    label=f"its detector start (mean {starts.mean():.3f})")
    ax.axvline(0.050, color="k", lw=0.6, ls=":")            # issue 17's target for the shipped model's mean
    ax.set_xlabel("error / outer-eye-corner distance (28 shared points)")
    ax.set_ylabel("fraction of faces (detector failures never count)")
    ax.set_title("Landmarker on 300-W HELEN training faces")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    IMG.mkdir(exist_ok=True)
    with atomic_path(IMG / "landmarker_ced.png") as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    print("wrote docs/img/landmarker_ced.png")


# -- issue 17: the 3-D renderer ----------------------------------------------------------------

RENDER_EYE_PX = 110.0                          # the renders' outer-eye-corner distance, before the tiles
RENDERS_3D_SEEDS = (6, 3, 11, 14, 12, 22)      # a mix: yaw -21..+34, four expressions, four hair styles
RENDERS_2D_SEEDS = (0, 1, 2, 3, 4, 5)
TILE_PX, TILE_EYE_PX = 150, 60.0               # the tile covers 2.5 eye distances: the landmarks' box x ~1.6


def _face_tile(image, points, layout, caption=""):
    """``image`` framed on the centre of its landmarks' box and scaled so its outer eye corners are
    ``TILE_EYE_PX`` apart (every tile at the same scale), the landmarks drawn small."""
    outer = list(get_layout(layout).outer_eye_corners())
    scale = TILE_EYE_PX / float(np.linalg.norm(points[outer[0]] - points[outer[1]]))
    side = int(np.ceil(TILE_PX / scale))
    x0, y0 = (np.round(0.5 * (points.min(0) + points.max(0)) - side / 2).astype(int))
    framed = cv2.copyMakeBorder(image, side, side, side, side, cv2.BORDER_CONSTANT, value=(255, 255, 255))
    crop = framed[y0 + side:y0 + 2 * side, x0 + side:x0 + 2 * side]
    tile = cv2.resize(crop, (TILE_PX, TILE_PX), interpolation=cv2.INTER_AREA)
    tile = draw_shape(tile, (points - [x0, y0]) * (TILE_PX / side), layout, radius=0.9, curves=False)
    if caption:
        cv2.rectangle(tile, (0, TILE_PX - 13), (TILE_PX, TILE_PX), (255, 255, 255), -1)
        _label(tile, caption, (3, TILE_PX - 3), 0.33)
    return tile


def _renders_3d_row():
    from app.data.simulate.render3d.photo import render_head

    tiles = []
    for seed in RENDERS_3D_SEEDS:
        r = render_head(np.random.default_rng(seed), eye_corner_px=RENDER_EYE_PX)
        tiles.append(_face_tile(r.image, r.points, "face80", f"3-D {r.meta['label']}, yaw {r.meta['yaw']:+.0f}"))
    return np.hstack(tiles)


def renders_3d():
    """Six 3-D renders of ICT heads above six 2-D renders, at the same scale (needs the full ICT kit)."""
    from app.data.simulate.ict.basis import full_kit_path
    from app.data.simulate.render import render_face

    if not full_kit_path().is_file():
        print(f"skipped renders_3d.png: {full_kit_path()} is absent")
        return
    tiles = []
    for seed in RENDERS_2D_SEEDS:
        r = render_face(np.random.default_rng(seed), eye_corner_px=RENDER_EYE_PX)
        tiles.append(_face_tile(r.image, r.points, "face80", f"2-D {r.meta['label']}"))
    # Photo-like noise does not compress: the smallest PNG keeps the picture under 400 KB.
    _save("renders_3d.png", np.vstack([_renders_3d_row(), np.hstack(tiles)]), (cv2.IMWRITE_PNG_COMPRESSION, 9))


def renders_vs_helen(path=Path("/tmp/w/renders_vs_helen.png")):
    """The 3-D renders above six HELEN photos at the same scale, for looking at only: HELEN is
    internal evaluation data, so this is written outside the repository and never by default."""
    from app.data.readers import read_photo_folder
    from app.paths import shared_data_dir

    folder = shared_data_dir() / "ibug68-helen-train"
    if not folder.exists():
        print(f"skipped {path}: {folder} is absent")
        return
    items = read_photo_folder(folder, 68)
    tiles = [_face_tile(cv2.imread(str(p)), shape, "ibug68", f"HELEN {p.stem}")
             for p, shape in items[::len(items) // 6][:6]]
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        cv2.imwrite(str(tmp), np.vstack([_renders_3d_row(), np.hstack(tiles)]))
    print(f"wrote {path}")


FIGURES = {"face80": face80, "simulated_grid": simulated_grid, "motion_modes": motion_modes,
           "conversions": conversions, "fig5": fig5, "fig6": fig6, "identity": identity,
           "landmarker_overlay": landmarker_overlay, "landmarker_ced": landmarker_ced, "renders_3d": renders_3d}
BY_NAME_ONLY = {"renders_vs_helen": renders_vs_helen}     # not docs/img pictures: never drawn by default

if __name__ == "__main__":
    from make_figures_ict import FIGURES as ICT_FIGURES

    FIGURES.update(ICT_FIGURES)

if __name__ == "__main__":
    for name in sys.argv[1:] or FIGURES:
        (FIGURES | BY_NAME_ONLY)[name]()
