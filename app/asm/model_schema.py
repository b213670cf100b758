"""What a landmarker model file (``Landmarker.save``) holds, checked as a whole before use.

``read_model(data)`` checks every array the landmarker uses -- type, shape, finiteness and
range; the search schedule's levels inside the pyramid and its iterations bounded; the mean
shape's eyes apart; the local experts' sizes those of their parameters -- and returns them;
arrays the model does not use are never read.  A failure is one ``ValueError`` naming the
field (``open_npz`` adds the file).
"""

from __future__ import annotations

from app.json_text import parse_json
from app.landmarks import get_layout
from app.limits import (
    MAX_MODEL_SPAN, MAX_MODEL_TEXT_CHARS, MAX_SEARCH_ITERATIONS, MAX_SEARCH_LEVELS, MAX_SEARCH_STEPS,
)
from app.pca import PCAModel
from app.schema import Array, Choice, Real, Whole, fail, read_arrays, text_member

FORMAT = "mien-asm"
FORMAT_VERSION = 2          # 2: the start model works from YuNet's five points (1: Haar boxes and eyes)
N_POINTS = 80               # face80
EYE_CORNER_PX = (8.0, 512.0)        # the search frame's eye-corner distance at level 0 (shipped: 72)
MIN_EYE_DISTANCE = 0.1      # of the mean shape (unit RMS radius; the shipped one 1.52)
MAX_WINDOW = 64             # a patch expert's window or search radius, level pixels
SPAN = {"low": -MAX_MODEL_SPAN, "high": MAX_MODEL_SPAN}

HEAD = {"layout": Array("text"), "local_kind": Array("text"), "frame": Array(shape=(2,)),
        "schedule": Array("int", ("steps", 2)), "shape_params": Array(shape=(3,))}
START = {"start_template": Array(shape=(5, 2), **SPAN), "start_mean": Array(shape=(N_POINTS, 2), **SPAN),
         "start_weights": Array(shape=(10, 2 * N_POINTS), **SPAN), "start_count": Array("int", (), low=1)}
# PatchExperts' params: n_levels, n_points, cell, grid, bins, sigma, ridge, train_offsets, mean_shift
# and (since the smoothing became a parameter) smoothing.
PATCH_PARAMS = (("n_levels", Whole(1, MAX_SEARCH_LEVELS)), ("n_points", Whole(N_POINTS, N_POINTS)),
                ("cell", Whole(1, 32)), ("grid", Whole(1, 16)), ("bins", Whole(1, 64)),
                ("sigma", Real(0.0, 100.0, above=True)), ("ridge", Real(0.0, 1000.0)),
                ("train_offsets", Whole(0, 100_000)), ("mean_shift", Real(0.0, 100.0)),
                ("smoothing", Real(0.0, 100.0)))
PROFILE_PARAMS = (("n_levels", Whole(1, MAX_SEARCH_LEVELS)), ("n_points", Whole(N_POINTS, N_POINTS)),
                  ("half_length", Whole(1, 32)), ("search", Whole(1, 32)), ("regularise", Real(0.0, 1000.0)))


def _params(values, specs, name: str, at_least: int) -> dict:
    """The named parameters of a ``params`` vector (whole ones given as floats)."""
    if not at_least <= len(values) <= len(specs):
        fail(f"{name} must hold {at_least} to {len(specs)} numbers, not {len(values)}")
    out = {}
    for (key, spec), value in zip(specs, values.tolist()):
        if isinstance(spec, Whole) and float(value).is_integer():
            value = int(value)
        out[key] = spec.check(value, f"{name} ({key})")
    return out


def read_head(data) -> None:
    """The format and its version (a newer or a Haar-era model is said so)."""
    if "format" not in data or text_member(data, "format", 32) != FORMAT:
        fail("not a Mien landmarker model")
    version = Array("int", ()).check(data["format_version"], "format_version", {}) if "format_version" in data else 0
    if version > FORMAT_VERSION:
        fail(f"model format version {version} is newer than this Mien")
    if version < 2:
        fail("a model for the Haar-cascade face detector of earlier versions; train it again (mien asm train)")


def read_model(data) -> tuple[dict, dict]:
    """(arrays, info) of a landmarker model file, every field checked (see the module docstring)."""
    read_head(data)
    arrays = read_arrays(data, HEAD)
    Choice(("face80",)).check(str(arrays["layout"]), "layout")
    kind = Choice(("patch", "profile")).check(str(arrays["local_kind"]), "local_kind")
    eye_px = Real(*EYE_CORNER_PX).check(float(arrays["frame"][0]), "frame (eye-corner pixels)")
    n_levels = float(arrays["frame"][1])
    n_levels = Whole(1, MAX_SEARCH_LEVELS).check(int(n_levels) if n_levels.is_integer() else n_levels,
                                                 "frame (pyramid levels)")
    _check_schedule(arrays["schedule"], n_levels)
    variance, max_modes, n_sd = arrays["shape_params"].tolist()
    Real(0.0, 1.0, above=True).check(variance, "shape_params (variance)")
    Real(1.0, 1000.0).check(max_modes, "shape_params (modes)")
    Real(0.0, 100.0, above=True).check(n_sd, "shape_params (n_sd)")
    shape = read_arrays(data, PCAModel.fields("shape_pca_", 2 * N_POINTS, MAX_MODEL_SPAN))
    mean = shape["shape_pca_mean"].reshape(-1, 2)
    if get_layout("face80").eye_corner_distance(mean) < MIN_EYE_DISTANCE:
        fail(f"shape_pca_mean must have its outer eye corners apart (at least {MIN_EYE_DISTANCE:g})")
    arrays.update(shape)
    arrays.update(read_arrays(data, START))
    arrays.update(_read_local(data, kind, n_levels))
    info = _info(data)
    return arrays, info


def _check_schedule(schedule, n_levels: int) -> None:
    if not 1 <= len(schedule) <= MAX_SEARCH_STEPS:
        fail(f"schedule must have 1 to {MAX_SEARCH_STEPS} steps, not {len(schedule)}")
    for k, (level, iterations) in enumerate(schedule.tolist()):
        Whole(0, n_levels - 1).check(level, f"schedule[{k}] (pyramid level)")
        Whole(1, MAX_SEARCH_ITERATIONS).check(iterations, f"schedule[{k}] (iterations)")


def _read_local(data, kind: str, n_levels: int) -> dict:
    """The local appearance model's arrays, their sizes those its parameters say."""
    params = read_arrays(data, {"local_params": Array(shape=("n",))})["local_params"]
    if kind == "profile":
        p = _params(params, PROFILE_PARAMS, "local_params", len(PROFILE_PARAMS))
        n = 2 * p["half_length"] + 1
        schema = {"mean": Array(shape=(n_levels, N_POINTS, n)), "icov": Array(shape=(n_levels, N_POINTS, n, n))}
        optional = ()
    else:
        p = _params(params, PATCH_PARAMS, "local_params", len(PATCH_PARAMS) - 1)
        window = Array("int", (n_levels,), low=1, high=MAX_WINDOW)
        schema = {"radii": window, "steps": window, "search_radii": window,
                  "weights": Array(shape=(n_levels, N_POINTS, p["grid"] ** 2 * p["bins"] + 1), **SPAN)}
        optional = ("steps", "search_radii")           # models written before they were parameters
    if p["n_levels"] != n_levels:
        fail(f"local_params (n_levels) must be the frame's {n_levels} levels, not {p['n_levels']}")
    arrays = read_arrays(data, schema, "local_", optional=optional)
    return {**arrays, "local_params": params}


def _info(data) -> dict:
    """What the model says it was trained on (shown, not used): a JSON object."""
    if "info" not in data:
        return {}
    info = parse_json(text_member(data, "info", MAX_MODEL_TEXT_CHARS), "info", "JSON")
    if not isinstance(info, dict):
        fail("info must be a JSON object")
    return info
