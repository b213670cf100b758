"""``face80``: Mien's default 80-point layout (see docs/face80.md for the picture).

The paper used 80 points on Cohn-Kanade faces.  This layout keeps iBUG-68's
mouth exactly (outer 12, inner 8) so annotated mouths convert without loss, and
spends the rest where expression motion needs resolution:

====  =======  ================================================================
 FC    0-14    jaw contour, subject's right face side at eye level -> chin (7) -> left
 RB   15-22    right brow, closed: outer end, 3 upper (outer->inner), inner end, 3 lower
 LB   23-30    left brow, closed: inner end, 3 upper (inner->outer), outer end, 3 lower
 RE   31-39    right eye: outer corner, 3 upper lid, inner corner, 3 lower lid, pupil
 LE   40-48    left eye: inner corner, 3 upper lid, outer corner, 3 lower lid, pupil
 NS   49-59    nasion 49, bridge 50-51, tip 52, right ala 53, base 54-58, left ala 59
 MS   60-79    outer lip 60-71 (iBUG 48-59), inner lip 72-79 (iBUG 60-67)
====  =======  ================================================================

Brows are closed outlines because a frown (AU4) thickens and bends the brow
body, which a single centre line cannot show; lids get three points each so
the lid arc (AU5 widening, AU6/7 narrowing) is captured.
"""

from __future__ import annotations

from app.landmarks.layout import STANDARD_TREE, Curve, Layout, mirror_from_pairs


def _names() -> tuple[str, ...]:
    names = [f"contour_{i:02d}" for i in range(15)]
    names += ["right_brow_outer", "right_brow_upper_1", "right_brow_upper_2", "right_brow_upper_3",
              "right_brow_inner", "right_brow_lower_3", "right_brow_lower_2", "right_brow_lower_1"]
    names += ["left_brow_inner", "left_brow_upper_3", "left_brow_upper_2", "left_brow_upper_1",
              "left_brow_outer", "left_brow_lower_1", "left_brow_lower_2", "left_brow_lower_3"]
    names += ["right_eye_outer", "right_upper_lid_1", "right_upper_lid_2", "right_upper_lid_3",
              "right_eye_inner", "right_lower_lid_3", "right_lower_lid_2", "right_lower_lid_1",
              "right_pupil"]
    names += ["left_eye_inner", "left_upper_lid_3", "left_upper_lid_2", "left_upper_lid_1",
              "left_eye_outer", "left_lower_lid_1", "left_lower_lid_2", "left_lower_lid_3",
              "left_pupil"]
    names += ["nasion", "nose_bridge_1", "nose_bridge_2", "nose_tip", "right_ala",
              "right_alar_base", "right_nostril", "subnasale", "left_nostril", "left_alar_base",
              "left_ala"]
    names += ["mouth_right", "upper_lip_right_2", "upper_lip_right_1", "upper_lip_top",
              "upper_lip_left_1", "upper_lip_left_2", "mouth_left", "lower_lip_left_2",
              "lower_lip_left_1", "lower_lip_bottom", "lower_lip_right_1", "lower_lip_right_2"]
    names += ["mouth_right_inner", "upper_lip_inner_right", "upper_lip_inner",
              "upper_lip_inner_left", "mouth_left_inner", "lower_lip_inner_left",
              "lower_lip_inner", "lower_lip_inner_right"]
    return tuple(names)


def _mirror() -> list[int]:
    pairs = [(i, 14 - i) for i in range(15)]
    pairs += [(15, 27), (16, 26), (17, 25), (18, 24), (19, 23), (20, 30), (21, 29), (22, 28)]
    pairs += [(31, 44), (32, 43), (33, 42), (34, 41), (35, 40), (36, 47), (37, 46), (38, 45), (39, 48)]
    pairs += [(49, 49), (50, 50), (51, 51), (52, 52), (53, 59), (54, 58), (55, 57), (56, 56)]
    pairs += [(60, 66), (61, 65), (62, 64), (63, 63), (67, 71), (68, 70), (69, 69)]
    pairs += [(72, 76), (73, 75), (74, 74), (77, 79), (78, 78)]
    return mirror_from_pairs(80, pairs)


def build() -> Layout:
    names = _names()
    anatomy_names = [
        "right_brow_outer", "right_brow_inner", "left_brow_inner", "left_brow_outer",
        "right_eye_outer", "right_eye_inner", "left_eye_inner", "left_eye_outer",
        "right_pupil", "left_pupil", "nasion", "nose_tip", "subnasale",
        "right_alar_base", "left_alar_base", "right_nostril", "left_nostril",
        "mouth_right", "mouth_left", "upper_lip_top", "lower_lip_bottom",
        "mouth_right_inner", "mouth_left_inner", "upper_lip_inner", "lower_lip_inner",
    ]
    anatomy = {n: names.index(n) for n in anatomy_names}
    anatomy.update({
        "chin": 7, "right_face_top": 0, "left_face_top": 14,
        "right_brow_middle": 17, "left_brow_middle": 25,
        "right_upper_lid": 33, "right_lower_lid": 37, "left_upper_lid": 42, "left_lower_lid": 46,
    })
    return Layout(
        name="face80",
        point_names=names,
        components={
            "FC": tuple(range(0, 15)), "RB": tuple(range(15, 23)), "LB": tuple(range(23, 31)),
            "RE": tuple(range(31, 40)), "LE": tuple(range(40, 49)), "NS": tuple(range(49, 60)),
            "MS": tuple(range(60, 80)),
        },
        tree=dict(STANDARD_TREE),
        curves=(
            Curve("contour", tuple(range(0, 15))),
            Curve("right_brow", tuple(range(15, 23)), closed=True),
            Curve("left_brow", tuple(range(23, 31)), closed=True),
            Curve("right_eye", tuple(range(31, 39)), closed=True),
            Curve("left_eye", tuple(range(40, 48)), closed=True),
            Curve("nose_bridge", (49, 50, 51, 52)),
            Curve("nose_base", (53, 54, 55, 56, 57, 58, 59)),
            Curve("outer_lips", tuple(range(60, 72)), closed=True),
            Curve("inner_lips", tuple(range(72, 80)), closed=True),
        ),
        anatomy=anatomy,
        mirror=_mirror(),
        control_sets={
            # Sect. 5.4: 3 per brow, 2 per eye, 4 on the mouth, 1 on the contour.
            "paper15": (15, 17, 19, 23, 25, 27, 33, 37, 42, 46, 60, 66, 63, 69, 7),
            "mouth": (60, 66, 63, 69),
            "brows": (15, 17, 19, 23, 25, 27),
        },
        opposing={
            "right_lids": ((32, 38), (33, 37), (34, 36)),
            "left_lids": ((41, 47), (42, 46), (43, 45)),
            "inner_lips": ((73, 79), (74, 78), (75, 77)),
            "outer_lips": ((61, 71), (62, 70), (63, 69), (64, 68), (65, 67)),
        },
        description="Mien's default 80-point layout",
    )
