"""``muct76``: the MUCT / Stasm 76-point layout.

0-14 jaw (right face side -> chin 7 -> left), 15-20 left brow (outer, 2 upper,
inner, 2 lower), 21-26 right brow (outer, 2 upper, inner, 2 lower), 27-31 right
eye (outer, top, inner, bottom, pupil), 32-36 left eye (same), 37-47 nose
(37/45 bridge sides, 38/44 nose sides, 39/43 alae, 40/42 alar bases,
41 subnasale, 46/47 nostrils), 48-59 outer lip, 60-62 lower inner lip,
63-65 upper inner lip, 66 centre of the mouth, 67 nose tip, 68-71 and
72-75 extra right/left lid points.  Checked by drawing the indices on MUCT
photos (origin top left, y down).
"""

from __future__ import annotations

from app.landmarks.layout import STANDARD_TREE, Curve, Layout, mirror_from_pairs


def _mirror() -> list[int]:
    pairs = [(i, 14 - i) for i in range(15)]
    pairs += [(21, 15), (22, 16), (23, 17), (24, 18), (25, 19), (26, 20)]
    pairs += [(27, 32), (28, 33), (29, 34), (30, 35), (31, 36)]
    pairs += [(68, 72), (69, 73), (70, 74), (71, 75)]
    pairs += [(37, 45), (38, 44), (39, 43), (40, 42), (46, 47)]
    pairs += [(48, 54), (49, 53), (50, 52), (55, 59), (56, 58)]
    pairs += [(60, 62), (63, 65)]
    return mirror_from_pairs(76, pairs)


def build() -> Layout:
    names = [f"jaw_{i:02d}" for i in range(15)]
    names += ["left_brow_outer", "left_brow_upper_outer", "left_brow_upper_inner", "left_brow_inner",
              "left_brow_lower_inner", "left_brow_lower_outer"]
    names += ["right_brow_outer", "right_brow_upper_outer", "right_brow_upper_inner",
              "right_brow_inner", "right_brow_lower_inner", "right_brow_lower_outer"]
    names += ["right_eye_outer", "right_eye_top", "right_eye_inner", "right_eye_bottom", "right_pupil"]
    names += ["left_eye_outer", "left_eye_top", "left_eye_inner", "left_eye_bottom", "left_pupil"]
    names += ["right_bridge_side", "right_nose_side", "right_ala", "right_alar_base", "subnasale",
              "left_alar_base", "left_ala", "left_nose_side", "left_bridge_side",
              "right_nostril", "left_nostril"]
    names += [f"outer_lip_{i:02d}" for i in range(12)]
    names += ["lower_lip_inner_right", "lower_lip_inner", "lower_lip_inner_left",
              "upper_lip_inner_left", "upper_lip_inner", "upper_lip_inner_right",
              "mouth_centre", "nose_tip"]
    names += ["right_upper_lid_outer", "right_upper_lid_inner", "right_lower_lid_inner",
              "right_lower_lid_outer", "left_upper_lid_outer", "left_upper_lid_inner",
              "left_lower_lid_inner", "left_lower_lid_outer"]
    index = {n: i for i, n in enumerate(names)}
    anatomy = {n: index[n] for n in (
        "left_brow_outer", "left_brow_inner", "right_brow_outer", "right_brow_inner",
        "right_eye_outer", "right_eye_inner", "left_eye_outer", "left_eye_inner",
        "right_pupil", "left_pupil", "subnasale", "nose_tip", "right_alar_base",
        "left_alar_base", "right_nostril", "left_nostril", "upper_lip_inner", "lower_lip_inner")}
    anatomy.update({
        "right_face_top": 0, "chin": 7, "left_face_top": 14,
        "mouth_right": 48, "upper_lip_top": 51, "mouth_left": 54, "lower_lip_bottom": 57,
        "right_upper_lid": 28, "right_lower_lid": 30, "left_upper_lid": 33, "left_lower_lid": 35,
    })
    return Layout(
        name="muct76",
        point_names=tuple(names),
        components={
            "FC": tuple(range(0, 15)), "LB": tuple(range(15, 21)), "RB": tuple(range(21, 27)),
            "RE": (27, 28, 29, 30, 31, 68, 69, 70, 71), "LE": (32, 33, 34, 35, 36, 72, 73, 74, 75),
            "NS": tuple(range(37, 48)) + (67,), "MS": tuple(range(48, 67)),
        },
        tree=dict(STANDARD_TREE),
        curves=(
            Curve("contour", tuple(range(0, 15))),
            Curve("left_brow", tuple(range(15, 21)), closed=True),
            Curve("right_brow", tuple(range(21, 27)), closed=True),
            Curve("right_eye", (27, 68, 28, 69, 29, 70, 30, 71), closed=True),
            Curve("left_eye", (32, 72, 33, 73, 34, 74, 35, 75), closed=True),
            Curve("nose", (37, 38, 39, 40, 41, 42, 43, 44, 45)),
            Curve("outer_lips", tuple(range(48, 60)), closed=True),
            Curve("inner_lips", (48, 65, 64, 63, 54, 62, 61, 60), closed=True),
        ),
        anatomy=anatomy,
        mirror=_mirror(),
        control_sets={
            "paper15": (21, 22, 24, 18, 16, 15, 28, 30, 33, 35, 48, 54, 51, 57, 7),
            "mouth": (48, 54, 51, 57),
        },
        opposing={
            "right_lids": ((68, 71), (28, 30), (69, 70)), "left_lids": ((72, 75), (33, 35), (73, 74)),
            "inner_lips": ((65, 60), (64, 61), (63, 62)),
            "outer_lips": ((49, 59), (50, 58), (51, 57), (52, 56), (53, 55)),
        },
        description="MUCT / Stasm 76 points",
    )
