"""Calibration of the simulated expressions against real neutral/expression pairs.

For smile and anger, the mean displacement of the points face80 and ar22 share
(mouth corners, lip centres, brow ends, chin) is measured on real AR pairs and
on simulated pairs converted to ar22, in the same way: the expression face is
aligned to its neutral by the four eye corners (least-squares similarity, as the
model's training does), and displacements are divided by the neutral's
outer-eye-corner distance (the inter-ocular distance of the 300-W measure).

A row meets the target when the simulated magnitude is within +/-30 % of the
real one and its direction within 20 degrees.  Where the real mean motion is
indistinguishable from marking noise (under ``STILL_THRESHOLD`` of the
inter-ocular distance, or under 4 standard errors) it has no direction to
match; such a row meets the target when the simulated mean is within
``STILL_TOLERANCE`` of the real mean instead.
"""

from __future__ import annotations

import numpy as np

from app.data.pairs import PairsArchive
from app.landmarks import convert, get_layout

CALIBRATION_POINTS = ("mouth_right", "mouth_left", "upper_lip_top", "lower_lip_bottom",
                      "right_brow_outer", "right_brow_inner", "left_brow_inner", "left_brow_outer",
                      "chin")
EXPRESSIONS = ("happy", "anger")
MAGNITUDE_TOLERANCE = 0.30
ANGLE_TOLERANCE_DEG = 20.0
STILL_THRESHOLD = 0.015
STILL_TOLERANCE = 0.012


def normalised_motion(pairs: PairsArchive) -> np.ndarray:
    """Displacements (K, N, 2) after eye-corner alignment, in units of eye-corner distance."""
    return aligned_motion(pairs.neutral, pairs.expression, pairs.layout)


def aligned_motion(first: np.ndarray, second: np.ndarray, layout: str) -> np.ndarray:
    """``second`` (K, N, 2) aligned onto ``first`` by the four eye corners, minus ``first``, in
    units of ``first``'s outer-eye-corner distance."""
    lay = get_layout(layout)
    aligned = lay.align_by_eye_corners(second, first)
    return (aligned - first) / lay.eye_corner_distance(first)[:, None, None]


def _angle_between(u: np.ndarray, v: np.ndarray) -> float:
    cos = float(np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v) + 1e-15))
    return float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))


def calibration_rows(real: PairsArchive, simulated: PairsArchive) -> list[dict]:
    """One row per expression x shared point comparing real and simulated mean motion."""
    if real.layout != "ar22":
        raise ValueError("calibration compares against AR 22-point pairs")
    sim22 = simulated.with_shapes(convert(simulated.neutral, simulated.layout, "ar22"),
                                  convert(simulated.expression, simulated.layout, "ar22"), "ar22")
    layout = get_layout("ar22")
    rows = []
    for label in EXPRESSIONS:
        real_sel = real.select(real.label == label)
        sim_sel = sim22.select(sim22.label == label)
        if len(real_sel) == 0 or len(sim_sel) == 0:
            raise ValueError(f"no {label} pairs to compare")
        real_motion, sim_motion = normalised_motion(real_sel), normalised_motion(sim_sel)
        for name in CALIBRATION_POINTS:
            i = layout.anatomy[name]
            r, s = real_motion[:, i].mean(0), sim_motion[:, i].mean(0)
            sem = float(real_motion[:, i].std(0).mean() / np.sqrt(len(real_motion)))
            r_mag, s_mag = float(np.linalg.norm(r)), float(np.linalg.norm(s))
            still = r_mag < max(STILL_THRESHOLD, 4 * sem)
            row = {
                "expression": label, "point": name,
                "real_dx": float(r[0]), "real_dy": float(r[1]), "real_magnitude": r_mag,
                "sim_dx": float(s[0]), "sim_dy": float(s[1]), "sim_magnitude": s_mag,
                "real_sem": sem, "still": bool(still),
            }
            if still:
                diff = float(np.linalg.norm(s - r))
                row.update(difference=diff, within_target=bool(diff <= STILL_TOLERANCE))
            else:
                ratio = s_mag / r_mag
                angle = _angle_between(r, s)
                row.update(magnitude_ratio=ratio, angle_deg=angle,
                           within_target=bool(abs(ratio - 1) <= MAGNITUDE_TOLERANCE
                                              and angle <= ANGLE_TOLERANCE_DEG))
            rows.append(row)
    return rows


def format_rows(rows: list[dict]) -> str:
    header = (f"{'expression':10s} {'point':18s} {'real dx,dy':>17s} {'sim dx,dy':>17s} "
              f"{'|real|':>7s} {'|sim|':>7s} {'ratio':>6s} {'angle':>6s}  ok")
    lines = [header, "-" * len(header)]
    for r in rows:
        ratio = "still" if r["still"] else f"{r['magnitude_ratio']:.2f}"
        angle = f"{r['difference']:.3f}" if r["still"] else f"{r['angle_deg']:.1f}"
        lines.append(
            f"{r['expression']:10s} {r['point']:18s} {r['real_dx']:+.3f},{r['real_dy']:+.3f}   "
            f"{r['sim_dx']:+.3f},{r['sim_dy']:+.3f}   {r['real_magnitude']:7.3f} {r['sim_magnitude']:7.3f} "
            f"{ratio:>6s} {angle:>6s}  {'yes' if r['within_target'] else 'NO'}")
    passed = sum(r["within_target"] for r in rows)
    lines.append(f"{passed}/{len(rows)} rows within target (magnitude +/-{MAGNITUDE_TOLERANCE:.0%}, "
                 f"direction {ANGLE_TOLERANCE_DEG:.0f} deg; still rows: |sim - real| <= {STILL_TOLERANCE})")
    return "\n".join(lines)
