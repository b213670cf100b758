"""Parametric identity model: a neutral face80 face in 3-D from anthropometric proportions.

Measurements are adult norms from Farkas, *Anthropometry of the Head and Face*
(2nd ed., 1994) and Farkas et al., "International anthropometric study of facial
morphology" (J. Craniofac. Surg. 16(4), 2005), rounded; standard deviations are
theirs, pooled over sexes.  Sex shifts a few of them (brow height and
thickness, jaw, lips).  No number here is fitted to any landmark set.

Canonical frame, millimetres: origin between the inner eye corners (endocanthia),
x towards the subject's left (image right), y down, z towards the viewer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.landmarks.curves import resample_curve

# name: (mean mm, sd mm, what)  -- Farkas landmark codes in brackets.
MEASUREMENTS = {
    "intercanthal": (32.0, 2.6, "en-en, inner eye corner distance"),
    "fissure_length": (30.5, 1.6, "ex-en, palpebral fissure length"),
    "fissure_height": (10.0, 1.2, "ps-pi, palpebral fissure height (open eye)"),
    "canthal_tilt_deg": (4.0, 2.5, "ex above en, degrees"),
    "brow_height": (15.5, 3.0, "lower brow edge above the canthal line at mid-eye"),
    "brow_inner_height": (13.0, 3.0, "inner brow end above the canthal line"),
    "brow_outer_height": (10.0, 3.0, "outer brow end above the canthal line"),
    "brow_arch": (2.5, 1.2, "arch of the brow above the end-to-end line"),
    "brow_thickness": (9.0, 2.0, "brow body height at its inner third"),
    "brow_inner_offset": (1.0, 2.0, "inner brow end lateral of the inner canthus"),
    "brow_outer_offset": (6.0, 3.0, "outer brow end lateral of the outer canthus"),
    "nasion_height": (7.0, 3.0, "n above the canthal line"),
    "nose_height": (52.0, 3.5, "n-sn"),
    # In a frontal view the tip's lobule rises above the columella base: the columella points
    # forward-up (nasolabial angle ~105 deg) and the lobule adds its own height.
    "tip_above_subnasale": (12.0, 2.5, "prn above sn in the frontal view"),
    "nose_width": (34.0, 3.0, "al-al"),
    "alar_base_width": (31.0, 2.5, "ac-ac, alar crease to alar crease"),
    "mouth_width": (52.0, 3.5, "ch-ch"),
    "upper_lip_height": (21.0, 2.5, "sn-sto"),
    "upper_vermilion": (8.0, 1.5, "ls-sto"),
    "lower_vermilion": (9.5, 1.5, "sto-li"),
    "lip_line_curve": (1.0, 1.2, "mouth corners above the stomion"),
    "lower_face_height": (45.0, 4.0, "sto-gn"),
    "face_width": (132.0, 7.0, "zy-zy, bizygomatic width"),
    "jaw_width": (100.0, 8.0, "go-go, bigonial width"),
    "tragion_width": (145.0, 7.0, "t-t, where the ears meet the face"),
    # Soft tissue over the bone widens the visible outline (De Greef et al., Forensic Sci.
    # Int. 159S, 2006: ~7 mm over the zygoma, ~14 mm over the gonion).
    "zygoma_soft_tissue": (7.0, 2.0, "tissue depth over the zygomatic arch"),
    "gonion_soft_tissue": (14.0, 4.0, "tissue depth over the gonion"),
    "gonion_below_stomion": (8.0, 6.0, "go below sto"),
    "chin_width": (32.0, 5.0, "width of the chin's flat lower edge"),
}

# Shift per unit of the sex factor (+1 male, -1 female), half the male-female gap.
SEX_SHIFT = {
    "brow_height": -1.5, "brow_inner_height": -1.5, "brow_outer_height": -1.5, "brow_arch": -0.6,
    "brow_thickness": 1.2, "face_width": 3.5, "jaw_width": 5.0, "lower_face_height": 2.5,
    "nose_height": 2.0, "nose_width": 1.8, "mouth_width": 1.5, "upper_vermilion": -0.4,
    "lower_vermilion": -0.4,
}
BILATERAL = ("fissure_length", "fissure_height", "canthal_tilt_deg", "brow_height",
             "brow_inner_height", "brow_outer_height", "brow_arch", "brow_inner_offset",
             "brow_outer_offset")
SIZE_SD = 0.04          # common size factor: distances scale together (r ~ 0.5 between them)
RESIDUAL_FRACTION = 0.8  # what is left of each sd after the common size factor
ASYMMETRY_FRACTION = 0.35  # sd of the left/right difference of a bilateral measurement, in its sd


@dataclass(frozen=True)
class Identity:
    """One simulated person: measurements (per side where bilateral) and the 3-D neutral face."""

    measurements: dict
    sex: float
    points3d: np.ndarray  # (80, 3) canonical millimetres

    @property
    def eye_corner_distance(self) -> float:
        return float(np.linalg.norm(self.points3d[31, :2] - self.points3d[44, :2]))


def sample_measurements(rng: np.random.Generator) -> tuple[dict, float]:
    sex = float(rng.choice([-1.0, 1.0]))
    size = 1.0 + SIZE_SD * rng.standard_normal()
    values: dict = {}
    for name, (mean, sd, _) in MEASUREMENTS.items():
        base = mean + SEX_SHIFT.get(name, 0.0) * sex
        if not name.endswith("_deg") and name not in ("lip_line_curve", "brow_inner_offset", "brow_arch"):
            base *= size
        value = base + RESIDUAL_FRACTION * sd * rng.standard_normal()
        if name in BILATERAL:
            # The two sides of one face differ by much less than two people do.
            side = ASYMMETRY_FRACTION * sd * rng.standard_normal(2)
            values[name] = (value + side[0], value + side[1])   # (right, left)
        else:
            values[name] = value
    return values, sex


def _positive(x: float, floor: float) -> float:
    return max(float(x), floor)


def _eye(m: dict, side: int, sign: float) -> np.ndarray:
    """Nine eye points of one side: outer, 3 upper lid (outer->inner), inner, 3 lower lid, pupil.

    ``sign`` is -1 for the right eye (negative x), +1 for the left.
    """
    half_en = m["intercanthal"] / 2
    length = _positive(m["fissure_length"][side], 22.0)
    height = _positive(m["fissure_height"][side], 6.0)
    tilt = np.radians(m["canthal_tilt_deg"][side])
    inner = np.array([sign * half_en, 0.0, 0.0])
    outer = np.array([sign * (half_en + length * np.cos(tilt)), -length * np.sin(tilt), -10.0])
    u = np.array([0.25, 0.5, 0.75])                     # from outer (0) to inner (1)
    base = outer[None] + u[:, None] * (inner - outer)[None]
    upper = base.copy()
    upper[:, 1] -= 0.62 * height * np.array([0.74, 1.0, 0.80])
    upper[:, 2] += 3.0
    lower = base.copy()
    lower[:, 1] += 0.38 * height * np.array([0.78, 1.0, 0.74])
    lower[:, 2] += 1.5
    pupil = base[1] + np.array([0.0, -0.12 * height, 4.0])
    return np.vstack([outer, upper, inner, lower[::-1], pupil])


def _brow(m: dict, side: int, sign: float, eye: np.ndarray) -> np.ndarray:
    """Eight brow points: outer end, 3 upper (outer->inner), inner end, 3 lower (inner->outer)."""
    inner_x = sign * (m["intercanthal"] / 2 + m["brow_inner_offset"][side])
    outer_x = eye[0, 0] + sign * m["brow_outer_offset"][side]
    t = np.array([0.0, 0.25, 0.5, 0.75, 1.0])            # inner (0) -> outer (1)
    x = inner_x + t * (outer_x - inner_x)
    y_inner = -m["brow_inner_height"][side]
    y_outer = -m["brow_outer_height"][side]
    mid_lower = -m["brow_height"][side]
    line = y_inner + t * (y_outer - y_inner)
    # Lower edge: through the ends and the mid-eye height, with the arch peaking at ~0.65.
    arch = np.maximum(m["brow_arch"][side], 0.0) * np.sin(np.pi * t ** 0.75)
    lower_y = line + (mid_lower - (y_inner + y_outer) / 2) * np.sin(np.pi * t) - arch
    # The brow sits on the orbital rim: its lower edge stays clear of the upper lid.
    lid_top = eye[1:4, 1].min()
    lower_y = np.minimum(lower_y, lid_top - 5.0)
    thick = _positive(m["brow_thickness"], 4.0) * (1.0 - 0.55 * t)   # tapers to the tail
    upper_y = lower_y - thick
    z = 6.0 - 14.0 * t
    inner_end = np.array([x[0], (lower_y[0] + upper_y[0]) / 2 + 1.0, z[0]])
    outer_end = np.array([x[4], (lower_y[4] + upper_y[4]) / 2, z[4]])
    upper = np.column_stack([x[1:4], upper_y[1:4], z[1:4] + 1.0])       # inner -> outer
    lower = np.column_stack([x[1:4], lower_y[1:4], z[1:4]])
    return np.vstack([outer_end, upper[::-1], inner_end, lower])


def _nose(m: dict) -> np.ndarray:
    y_n = -m["nasion_height"]
    y_sn = y_n + m["nose_height"]
    y_tip = y_sn - _positive(m["tip_above_subnasale"], 1.0)
    half_al = m["nose_width"] / 2
    half_sb = min(m["alar_base_width"] / 2, half_al - 1.0)
    pts = [
        (0.0, y_n, 8.0),
        (0.0, y_n + (y_tip - y_n) / 3, 14.0),
        (0.0, y_n + 2 * (y_tip - y_n) / 3, 21.0),
        (0.0, y_tip, 30.0),
        (-half_al, y_sn - 7.0, 12.0),
        (-half_sb, y_sn - 2.5, 13.0),
        (-half_sb * 0.5, y_sn - 1.0, 19.0),
        (0.0, y_sn, 20.0),
        (half_sb * 0.5, y_sn - 1.0, 19.0),
        (half_sb, y_sn - 2.5, 13.0),
        (half_al, y_sn - 7.0, 12.0),
    ]
    return np.array(pts)


def _mouth(m: dict, y_sn: float) -> np.ndarray:
    hw = m["mouth_width"] / 2
    y_sto = y_sn + m["upper_lip_height"]
    up = _positive(m["upper_vermilion"], 3.0)
    lo = _positive(m["lower_vermilion"], 4.0)
    bend = m["lip_line_curve"]

    def lip_line(x):  # the contact line of closed lips; corners ``bend`` mm above the centre
        return y_sto - bend * (np.asarray(x) / hw) ** 2

    outer_x = np.array([-1.0, -0.6, -0.25, 0.0, 0.25, 0.6, 1.0]) * hw
    upper_h = np.array([0.0, 0.75, 1.1, 1.0, 1.1, 0.75, 0.0]) * up
    upper = np.column_stack([outer_x, lip_line(outer_x) - upper_h, [-2, 8, 14, 16, 14, 8, -2]])
    lower_x = np.array([0.6, 0.25, 0.0, -0.25, -0.6]) * hw
    lower_h = np.array([0.65, 0.95, 1.0, 0.95, 0.65]) * lo
    lower = np.column_stack([lower_x, lip_line(lower_x) + lower_h, [7, 12, 14, 12, 7]])
    inner_corner = hw - 2.5
    ix = np.array([-inner_corner, -0.35 * hw, 0.0, 0.35 * hw, inner_corner])
    inner_upper = np.column_stack([ix, lip_line(ix) - 0.3, [2, 10, 12, 10, 2]])
    lx = np.array([0.35 * hw, 0.0, -0.35 * hw])
    inner_lower = np.column_stack([lx, lip_line(lx) + 0.3, [10, 12, 10]])
    return np.vstack([upper, lower, inner_upper, inner_lower])


def _contour(m: dict, y_sto: float) -> np.ndarray:
    """15 points of the visible face outline: right side at eye level -> chin (7) -> left side.

    The outline is the silhouette of the soft tissue: the ear junction at the top,
    the cheek over the zygoma, the jaw over the gonion, then the chin.
    """
    y_gn = y_sto + m["lower_face_height"]
    y_go = y_sto + m["gonion_below_stomion"]
    half_top = m["tragion_width"] / 2 - 2.0
    half_zy = max(m["face_width"] / 2 + _positive(m["zygoma_soft_tissue"], 2.0), half_top - 6.0)
    half_go = min(m["jaw_width"] / 2 + _positive(m["gonion_soft_tissue"], 4.0), half_zy - 4.0)
    half_chin = min(m["chin_width"] / 2, half_go - 12.0)
    halves = []
    for sign in (-1.0, 1.0):
        ctrl = np.array([
            (sign * half_top, 4.0, -62.0),
            (sign * half_zy, 24.0, -50.0),
            (sign * (0.5 * (half_zy + half_go) + 2.0), 0.5 * (24.0 + y_go), -42.0),
            (sign * half_go, y_go, -34.0),
            # The mandible's lower border curves round from the angle to the chin.
            (sign * (0.72 * half_go + 0.28 * half_chin), y_go + 0.58 * (y_gn - y_go), -22.0),
            (sign * half_chin, y_gn - 3.0, -5.0),
            (0.0, y_gn, 8.0),
        ])
        halves.append(resample_curve(ctrl, 8))
    right, left = halves
    return np.vstack([right, left[:-1][::-1]])


def build_neutral(m: dict) -> np.ndarray:
    """The 80 face80 points (3-D, mm) of the neutral face with measurements ``m``."""
    right_eye = _eye(m, 0, -1.0)
    left_eye_outer_first = _eye(m, 1, 1.0)
    # face80's left eye starts at the inner corner: inner, upper (inner->outer), outer, lower (outer->inner)
    left_eye = np.vstack([left_eye_outer_first[4], left_eye_outer_first[3:0:-1], left_eye_outer_first[0],
                          left_eye_outer_first[7:4:-1], left_eye_outer_first[8]])
    right_brow = _brow(m, 0, -1.0, right_eye)
    lb = _brow(m, 1, 1.0, left_eye_outer_first)
    # face80's left brow: inner end, upper (inner->outer), outer end, lower (outer->inner)
    left_brow = np.vstack([lb[4], lb[3:0:-1], lb[0], lb[7:4:-1]])
    nose = _nose(m)
    y_sn = nose[7, 1]
    mouth = _mouth(m, y_sn)
    contour = _contour(m, y_sn + m["upper_lip_height"])
    pts = np.vstack([contour, right_brow, left_brow, right_eye, left_eye, nose, mouth])
    assert pts.shape == (80, 3)
    return pts


def sample_identity(rng: np.random.Generator, jitter_mm: float = 0.5) -> Identity:
    """A random person: measurements, then small independent shape detail per point."""
    m, sex = sample_measurements(rng)
    pts = build_neutral(m)
    pts = pts + np.concatenate([jitter_mm * rng.standard_normal((80, 2)), np.zeros((80, 1))], axis=1)
    return Identity(measurements=m, sex=sex, points3d=pts)
