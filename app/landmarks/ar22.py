"""``ar22``: the FGnet 22-point markup of the AR face database.

0/1 right/left pupil, 2/3 right/left mouth corner, 4/5 right brow outer/inner,
6/7 left brow inner/outer, 8 right temple, 9/10 right eye outer/inner corner,
11/12 left eye inner/outer corner, 13 left temple, 14 nose tip, 15/16
right/left nostril, 17 upper lip top, 18 lower lip bottom, 19 chin, 20/21
right/left jaw side at mouth level (checked against the markup PDF's picture).

The layout has no lids and only brow ends, so its ``paper15`` control set is
the paper's selection restricted to what exists: 2 points per brow, 4 on the
mouth and the chin (9 controls).
"""

from __future__ import annotations

from app.landmarks.layout import STANDARD_TREE, Curve, Layout, mirror_from_pairs

NAMES = (
    "right_pupil", "left_pupil", "mouth_right", "mouth_left",
    "right_brow_outer", "right_brow_inner", "left_brow_inner", "left_brow_outer",
    "right_face_top", "right_eye_outer", "right_eye_inner", "left_eye_inner", "left_eye_outer",
    "left_face_top", "nose_tip", "right_nostril", "left_nostril",
    "upper_lip_top", "lower_lip_bottom", "chin", "right_jaw_mouth_level", "left_jaw_mouth_level",
)


def build() -> Layout:
    mirror = mirror_from_pairs(22, [(0, 1), (2, 3), (4, 7), (5, 6), (8, 13), (9, 12), (10, 11), (15, 16), (20, 21)])
    return Layout(
        name="ar22",
        point_names=NAMES,
        components={
            "RE": (0, 9, 10), "LE": (1, 11, 12), "RB": (4, 5), "LB": (6, 7),
            "NS": (14, 15, 16), "MS": (2, 3, 17, 18), "FC": (8, 13, 19, 20, 21),
        },
        tree=dict(STANDARD_TREE),
        curves=(
            Curve("right_brow", (4, 5)), Curve("left_brow", (6, 7)),
            Curve("right_eye", (9, 0, 10)), Curve("left_eye", (11, 1, 12)),
            Curve("nose", (15, 14, 16)), Curve("outer_lips", (2, 17, 3, 18), closed=True),
            Curve("contour", (8, 20, 19, 21, 13)),
        ),
        anatomy={n: i for i, n in enumerate(NAMES)},
        mirror=mirror,
        control_sets={"paper15": (4, 5, 6, 7, 2, 3, 17, 18, 19), "mouth": (2, 3, 17, 18)},
        opposing={"outer_lips": ((17, 18),)},
        description="FGnet AR face database markup, 22 points",
    )
