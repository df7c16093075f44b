"""Inspection of footage: motion and appearance statistics (``windcam inspect``)."""

from windcam.inspect.motion import MotionParams, MotionReport, inspect_motion, read_footage

__all__ = ["MotionParams", "MotionReport", "inspect_motion", "read_footage"]
