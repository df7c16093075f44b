"""Prediction on a single-tree video with a fixed camera (``windcam predict``)."""

from windcam.predict.video import PredictResult, predict_video

__all__ = ["PredictResult", "predict_video"]
