"""Photo-to-photo variation of a neutral face: the floor under every expression pair.

Two photos of the same neutral face differ by the annotator's marking noise, by
head motion the eye-corner alignment cannot remove (turns, nods), and by how a
relaxed face varies (jaw, lips).  Every real neutral/expression pair carries the
same variation on top of the expression.  Measured here like the motion of a pair
(``calibrate.normalised_motion``: the second photo aligned to the first by the
four eye corners, divided by the first's outer-eye-corner distance) on the AR
people marked neutral twice (``readers.read_ar22_repeats``), and on each
simulator's people photographed neutral twice (``generator.simulate_repeats``).

A point's variation is the root-mean-square length of its displacement about the
mean displacement: the mean is a systematic difference between the two photos
(AR's second photo is lit from the left, and the marks on the shadowed side
shift), not variation.
"""

from __future__ import annotations

import numpy as np

from app.data.calibrate import aligned_motion
from app.landmarks import convert, get_layout


def repeat_variation(first: np.ndarray, second: np.ndarray, layout: str) -> tuple[np.ndarray, np.ndarray]:
    """Per point (N,): root-mean-square displacement about the mean, and the mean (N, 2), in
    outer-eye-corner distances of the first photo."""
    first, second = np.asarray(first, dtype=float), np.asarray(second, dtype=float)
    if first.ndim != 3 or first.shape != second.shape or len(first) < 2:
        raise ValueError("repeated photos need at least two people, the same shape for both photos")
    motion = aligned_motion(first, second, layout)
    mean = motion.mean(0)
    return np.sqrt(((motion - mean) ** 2).sum(-1).mean(0)), mean


def repeat_rows(real_first: np.ndarray, real_second: np.ndarray,
                sim_first: np.ndarray, sim_second: np.ndarray, sim_layout: str = "face80") -> list[dict]:
    """One row per AR point: the real and the simulated variation of a repeated neutral.

    ``real_*`` are AR 22-point shapes, ``sim_*`` the simulator's (converted to ar22).
    """
    real_rms, real_mean = repeat_variation(real_first, real_second, "ar22")
    sim_rms, _ = repeat_variation(convert(sim_first, sim_layout, "ar22"),
                                  convert(sim_second, sim_layout, "ar22"), "ar22")
    names = get_layout("ar22").point_names
    return [{"point": name, "real": float(r), "sim": float(s), "ratio": float(r / s) if s > 0 else float("inf"),
             "real_shift": float(np.linalg.norm(m))}
            for name, r, s, m in zip(names, real_rms, sim_rms, real_mean)]


def format_repeat_rows(rows: list[dict]) -> str:
    header = f"{'point':24s} {'real':>7s} {'sim':>7s} {'real/sim':>8s} {'real shift':>10s}"
    lines = [header, "-" * len(header)]
    for r in rows:
        lines.append(f"{r['point']:24s} {r['real']:7.4f} {r['sim']:7.4f} {r['ratio']:8.2f} {r['real_shift']:10.4f}")
    real = np.sqrt(np.mean([r["real"] ** 2 for r in rows]))
    sim = np.sqrt(np.mean([r["sim"] ** 2 for r in rows]))
    lines.append(f"all points: real {real:.4f}, simulated {sim:.4f} (real/sim {real / sim:.2f}); "
                 "root-mean-square displacement about the mean / outer-eye-corner distance")
    return "\n".join(lines)
