"""``mien bench propagation``: latency of ``ExpressionModel.propagate`` while dragging.

A drag is what the editor does: mouse-down picks the controls (the first call for
that face and control pattern compiles the propagation), then every mouse move
solves for new targets -- 120 of them, a 2-second drag at 60 events a second.  Figures: median and p99 over all calls, and separately
over first calls ("cold") and moves ("move"), for 1, 5 and 15 controls in both
propagation modes.

The guard (``guard``): what the naturalness test costs on top of the raw MAP.  Two neutrals: the
model's mean face at 250 px between the outer eye corners, and the bundled sample photo's
landmarks (118 px, so the same jitter is twice as large for it: 38 % of its drags are held
back, by the prior's ranges -- the mean face at 118 px: 30 %); the 15 controls each jittered by N(0, 4 px) on every call, the pattern compiled once;
the same calls with ``natural=False`` and with the guard, interleaved, so both see the same
load.  The calls the guard held back (``held_back``: they run its line searches) and the free
ones are also timed apart, the held-back ones also in this thread's CPU time
(``held_back_cpu``: without the waits for a core that a loaded machine adds).  ``versus_grid``: the held-back drags solved again with the
reference grid search (``line_search="grid"``, the search before the closed form) -- how far
each followed, whether the plausibility test (``violations(face, neutral=...)``) accepts both
answers, and their largest point difference in eye-corner distances.

The FACS sliders (``action_unit_slider``): each action unit's slider pulled from 0 to 1 on a
new face, as the editor's mixer solves it; its first step compiles the unit's pattern.
"""

from __future__ import annotations

import time

import numpy as np


def _faces(count: int):
    from app.animation.normalization import align_expressions
    from app.data.simulate.generator import simulate_database
    from app.landmarks import get_layout

    pairs = simulate_database(people=count, seed=7, intensities=(1.0,))
    truth = align_expressions(pairs.neutral, pairs.expression, get_layout("face80"))
    return pairs.neutral, truth


def _percentiles(times: list[float]) -> dict:
    ms = np.asarray(times) * 1e3
    return {"median_ms": float(np.median(ms)), "p99_ms": float(np.percentile(ms, 99)), "calls": int(len(ms))}


def _timed(times: list[float]) -> dict:
    ms = np.asarray(times) * 1e3
    if not len(ms):
        return {"calls": 0}
    return {"median_ms": float(np.median(ms)), "p90_ms": float(np.percentile(ms, 90)),
            "p99_ms": float(np.percentile(ms, 99)), "max_ms": float(ms.max()), "calls": int(len(ms))}


def _guard_on(model, face: np.ndarray, calls: int) -> dict:
    from app.animation.evaluation import ranked_controls
    from app.landmarks.plausibility import violations

    controls = ranked_controls("face80", 15)
    raw, guarded = model.propagator("map-mp", natural=False), model.propagator("map-mp")
    rng = np.random.default_rng(0)
    times = {"raw": [], "guarded": [], "held_back": [], "free": [], "held_back_cpu": []}
    held = []
    for k in range(calls + 1):
        drags = {int(i): face[i] + rng.normal(0.0, 4.0, 2) for i in controls}
        for name, propagator in (("raw", raw), ("guarded", guarded)):
            start, cpu = time.perf_counter(), time.thread_time()
            result = propagator.propagate(face, drags)
            if k:                           # the first call compiles the pattern
                times[name].append(time.perf_counter() - start)
        if k:
            times["held_back" if result.held_back else "free"].append(times["guarded"][-1])
            if result.held_back:
                held.append((drags, result))
                times["held_back_cpu"].append(time.thread_time() - cpu)
    out = {name: _timed(t) for name, t in times.items()}
    out["held_back"]["share"] = len(held) / calls
    grid = model.propagator("map-mp", line_search="grid")
    iod = model.layout_.eye_corner_distance(face)
    followed, apart, plausible = [], [], {"closed_form": 0, "grid": 0}
    for drags, result in held:
        reference = grid.propagate(face, drags)
        followed.append(result.followed - reference.followed)
        apart.append(float(np.abs(result.face - reference.face).max()) / iod)
        plausible["closed_form"] += not any(violations(result.face, neutral=face).values())
        plausible["grid"] += not any(violations(reference.face, neutral=face).values())
    if held:
        f = np.asarray(followed)
        out["versus_grid"] = {"drags": len(held), "followed_minus_grid_median": float(np.median(f)),
                              "followed_minus_grid_min": float(f.min()), "followed_minus_grid_max": float(f.max()),
                              "further_or_equal_share": float(np.mean(f >= -1e-3)),
                              "max_point_difference_iod": float(max(apart)),
                              "plausible_closed_form": plausible["closed_form"], "plausible_grid": plausible["grid"]}
    return out


def _guard(model, calls: int) -> dict:
    from app.jobs.landmarks import sample_landmarks

    photo, _ = sample_landmarks()
    return {"mean_face_250px": _guard_on(model, model.mean_neutral() * 250.0 + 320.0, calls),
            "sample_photo": _guard_on(model, np.asarray(photo, dtype=float), calls)}


def run(quick: bool = False) -> dict:
    from app.animation import default_model
    from app.animation.evaluation import ranked_controls

    model = default_model()
    neutrals, truths = _faces(4 if quick else 12)
    drags_per_case = 4 if quick else 12
    moves = 20 if quick else 120         # a 2-second drag at 60 mouse events per second
    results = {}
    for mode in ("full", "two-subtree"):
        for n in (1, 5, 15):
            controls = ranked_controls("face80", n)
            all_times, cold, warm = [], [], []
            for d in range(drags_per_case):
                k = d % len(neutrals)
                neutral, truth = neutrals[k], truths[k]
                model.clear_cache()        # every drag starts from nothing compiled
                for step in range(moves):
                    t = (step + 1) / moves
                    drags = {int(i): neutral[i] + t * (truth[i] - neutral[i]) for i in controls}
                    start = time.perf_counter()
                    model.propagate(neutral, drags, mode=mode)
                    elapsed = time.perf_counter() - start
                    all_times.append(elapsed)
                    (cold if step == 0 else warm).append(elapsed)
            results[f"{mode}/{n}_controls"] = {"all": _percentiles(all_times), "cold": _percentiles(cold),
                                               "move": _percentiles(warm)}
    results["guard"] = _guard(model, 500 if quick else 5000)
    # Presets: the six expressions on a new face (nothing compiled before).
    times = []
    for label in ("happy", "anger", "disgust", "fear", "sadness", "surprise"):
        model.clear_cache()
        start = time.perf_counter()
        model.expression(neutrals[0], label)
        times.append(time.perf_counter() - start)
    results["expression_preset"] = _percentiles(times)
    results["action_unit_slider"] = _sliders(model, neutrals[0], 5 if quick else 30)
    return results


def _sliders(model, neutral, moves: int) -> dict:
    """Each learned action unit's slider pulled from 0 to 1 in ``moves`` steps, as the editor's
    mixer solves it (``ModelSolver.mix_controls``: the unit's own points besides the 15); the first
    step of a unit compiles its control pattern ("cold")."""
    from app.document.solver import ModelSolver
    from app.document.state import Mix

    solver = ModelSolver(model)
    cold, warm = [], []
    model.clear_cache()
    for au in getattr(model, "action_units_", ()):
        for step in range(moves):
            start = time.perf_counter()
            solver.propagate(neutral, solver.mix_controls(neutral, Mix(((f"au{au}", (step + 1) / moves),))),
                             "map-mp")
            (cold if step == 0 else warm).append(time.perf_counter() - start)
    if not cold:
        return {}
    return {"cold": _percentiles(cold), "move": _percentiles(warm)}
