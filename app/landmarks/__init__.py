"""Landmark layouts: what each point means, how layouts correspond and convert."""

from app.landmarks.convert import can_convert, convert
from app.landmarks.curves import resample_curve, smooth_curve
from app.landmarks.layout import COMPONENTS, Curve, Layout
from app.landmarks.registry import (
    DEFAULT_LAYOUT, correspondence, get_layout, layout_for_point_count, layout_names,
)

__all__ = [
    "COMPONENTS", "Curve", "Layout", "DEFAULT_LAYOUT", "get_layout", "layout_names",
    "layout_for_point_count", "correspondence", "convert", "can_convert", "smooth_curve",
    "resample_curve",
]
