"""Video I/O at the edges: writing (and, in the dataset stage, reading) H.264 MP4s."""

from windcam.video.writer import VideoWriter

__all__ = ["VideoWriter"]
