"""The landmarker benchmark's inputs: the sample photo and the frozen renders."""

from __future__ import annotations

import cv2

from app.asm.detect import FaceDetector
from app.bench.landmarker import BENCH_RENDERS, photos


def test_bench_photos_are_640_by_480_with_a_face_each():
    images = photos()
    assert len(images) == BENCH_RENDERS + 1
    detector = FaceDetector()
    for image in images:
        assert image.shape == (480, 640, 3)
        assert detector.detect(cv2.cvtColor(image, cv2.COLOR_BGR2GRAY))
