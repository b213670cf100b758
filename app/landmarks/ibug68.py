"""``ibug68``: the iBUG 300-W / Multi-PIE 68-point layout (also CK+'s order).

0-based: jaw 0-16, right brow 17-21, left brow 22-26, nose bridge 27-30,
nose base 31-35, right eye 36-41, left eye 42-47, outer lip 48-59, inner lip
60-67 ("right" is the subject's right, on the left of the image).
"""

from __future__ import annotations

from app.landmarks.layout import STANDARD_TREE, Curve, Layout, mirror_from_pairs


def _mirror() -> list[int]:
    pairs = [(i, 16 - i) for i in range(17)]
    pairs += [(17 + i, 26 - i) for i in range(5)]
    pairs += [(31, 35), (32, 34)]
    pairs += [(36, 45), (37, 44), (38, 43), (39, 42), (40, 47), (41, 46)]
    pairs += [(48, 54), (49, 53), (50, 52), (55, 59), (56, 58)]
    pairs += [(60, 64), (61, 63), (65, 67)]
    return mirror_from_pairs(68, pairs)


def build() -> Layout:
    names = [f"jaw_{i:02d}" for i in range(17)]
    names += [f"right_brow_{i}" for i in range(5)] + [f"left_brow_{i}" for i in range(5)]
    names += [f"nose_bridge_{i}" for i in range(4)] + [f"nose_base_{i}" for i in range(5)]
    names += [f"right_eye_{i}" for i in range(6)] + [f"left_eye_{i}" for i in range(6)]
    names += [f"outer_lip_{i:02d}" for i in range(12)] + [f"inner_lip_{i}" for i in range(8)]
    anatomy = {
        "right_face_top": 0, "chin": 8, "left_face_top": 16,
        "right_brow_outer": 17, "right_brow_middle": 19, "right_brow_inner": 21,
        "left_brow_inner": 22, "left_brow_middle": 24, "left_brow_outer": 26,
        "nasion": 27, "nose_tip": 30, "right_alar_base": 31, "right_nostril": 32, "subnasale": 33,
        "left_nostril": 34, "left_alar_base": 35,
        "right_eye_outer": 36, "right_eye_inner": 39, "left_eye_inner": 42, "left_eye_outer": 45,
        "mouth_right": 48, "upper_lip_top": 51, "mouth_left": 54, "lower_lip_bottom": 57,
        "mouth_right_inner": 60, "upper_lip_inner": 62, "mouth_left_inner": 64,
        "lower_lip_inner": 66,
    }
    return Layout(
        name="ibug68",
        point_names=tuple(names),
        components={
            "FC": tuple(range(0, 17)), "RB": tuple(range(17, 22)), "LB": tuple(range(22, 27)),
            "NS": tuple(range(27, 36)), "RE": tuple(range(36, 42)), "LE": tuple(range(42, 48)),
            "MS": tuple(range(48, 68)),
        },
        tree=dict(STANDARD_TREE),
        curves=(
            Curve("contour", tuple(range(0, 17))),
            Curve("right_brow", tuple(range(17, 22))),
            Curve("left_brow", tuple(range(22, 27))),
            Curve("nose_bridge", (27, 28, 29, 30)),
            Curve("nose_base", (31, 32, 33, 34, 35)),
            Curve("right_eye", tuple(range(36, 42)), closed=True),
            Curve("left_eye", tuple(range(42, 48)), closed=True),
            Curve("outer_lips", tuple(range(48, 60)), closed=True),
            Curve("inner_lips", tuple(range(60, 68)), closed=True),
        ),
        anatomy=anatomy,
        mirror=_mirror(),
        control_sets={
            "paper15": (17, 19, 21, 22, 24, 26, 38, 40, 43, 47, 48, 54, 51, 57, 8),
            "mouth": (48, 54, 51, 57),
        },
        opposing={
            "right_lids": ((37, 41), (38, 40)), "left_lids": ((43, 47), (44, 46)),
            "inner_lips": ((61, 67), (62, 66), (63, 65)),
            "outer_lips": ((49, 59), (50, 58), (51, 57), (52, 56), (53, 55)),
        },
        description="iBUG 300-W 68 points (CK+ order)",
    )
