"""The ICT source's pictures (``docs/make_figures.py ict_landmarks ict_pairs``).

``ict_landmarks`` draws the full mesh, so it needs ../shared/third_party/ict-facekit
and is skipped without it; ``ict_pairs`` needs only the shipped extract.
"""

from __future__ import annotations

import cv2
import numpy as np

from app.landmarks.draw import draw_shape


def _shade(posed: np.ndarray, p2: np.ndarray, triangles: np.ndarray, size) -> np.ndarray:
    """A grey Lambert picture of a posed mesh (image positions ``p2``): front faces only, far ones first."""
    img = np.full((size[1], size[0], 3), 255, np.uint8)
    a, b, c = p2[triangles[:, 0]], p2[triangles[:, 1]], p2[triangles[:, 2]]
    # The canonical frame is mirrored (y down): the kit's front faces wind the other way in the image.
    front = ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]) < 0
    normal = np.cross(posed[triangles[:, 1]] - posed[triangles[:, 0]], posed[triangles[:, 2]] - posed[triangles[:, 0]])
    normal = -normal / (np.linalg.norm(normal, axis=1, keepdims=True) + 1e-12)
    light = np.array([0.35, -0.45, 0.82])
    shade = 0.25 + 0.7 * np.clip(normal @ (light / np.linalg.norm(light)), 0, 1)
    order = np.argsort(posed[triangles, 2].mean(1))
    for t in order:
        if front[t]:
            grey = int(255 * shade[t])
            cv2.fillConvexPoly(img, np.round(p2[triangles[t]] * 4).astype(np.int32), (grey, grey, grey),
                               cv2.LINE_AA, shift=2)
    return img


def ict_landmarks():
    """The landmark table on the generic head: frontal, and turned 25 degrees with the outline."""
    from make_figures import _label, _save

    from app.data.simulate.camera import Camera, image_points, pose
    from app.data.simulate.ict.basis import full_kit_path, load_full_kit
    from app.data.simulate.ict.extract import default_rows
    from app.data.simulate.ict.mesh import face_triangles
    from app.data.simulate.ict.person import face80_image, landmark_rows
    from app.data.simulate.ict.table import CONTOUR

    if not full_kit_path().is_file():
        print(f"skipped ict_landmarks: {full_kit_path()} is absent")
        return
    kit, rows = load_full_kit(), default_rows()
    table = rows.table
    triangles = face_triangles(kit, ("face", "head_and_neck", "eyeball_left", "eyeball_right"))
    size = (620, 700)
    tiles = []
    for yaw, text in ((0.0, "frontal: face80 on the mesh, contour candidates"),
                      (25.0, "yaw 25: the contour on the outline (red: kit vertices)")):
        camera = Camera(yaw, 0.0, 0.0, 3.0, np.array([310.0, 250.0]), 650.0)
        vertices = pose(kit.basis.neutral, camera)
        posed_rows = pose(landmark_rows(kit.basis.neutral, table), camera)
        img = _shade(vertices, image_points(vertices, camera), triangles, size)
        candidates = image_points(posed_rows[table.contour_offsets[0]:table.contour_offsets[-1]], camera)
        for x, y in candidates:
            cv2.circle(img, (int(round(x)), int(round(y))), 1, (60, 170, 60), -1, cv2.LINE_AA)
        points = face80_image(landmark_rows(kit.basis.neutral, table), table, camera)
        if yaw:
            fixed = image_points(posed_rows[table.point_rows[CONTOUR]], camera)
            for x, y in fixed:
                cv2.circle(img, (int(round(x)), int(round(y))), 3, (40, 40, 220), -1, cv2.LINE_AA)
        img = draw_shape(img, points, "face80", radius=2.2, thickness=1)
        if not yaw:
            for i, (x, y) in enumerate(points):
                cv2.putText(img, str(i), (int(x) + 3, int(y) - 3), cv2.FONT_HERSHEY_SIMPLEX, 0.28, (0, 0, 0), 1,
                            cv2.LINE_AA)
        _label(img, text, (8, size[1] - 12), 0.45)
        tiles.append(img)
    _save("ict_landmarks.png", np.hstack(tiles))


def ict_pairs():
    """Simulated pairs per label, both sources: neutral grey, expression in colour (eye-corner aligned)."""
    from make_figures import _save

    from app.data.figures import people_by_expression_grid
    from app.data.simulate.generator import simulate_database

    grids = []
    for source in ("ict", "anthropometric"):
        pairs = simulate_database(people=3, seed=0, intensities=(1.0,), source=source)
        grids.append(people_by_expression_grid(pairs, people=3))
    _save("ict_pairs.png", np.vstack(grids))


FIGURES = {"ict_landmarks": ict_landmarks, "ict_pairs": ict_pairs}
