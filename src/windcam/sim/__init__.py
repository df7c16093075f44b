"""Synthetic tree scenes with known wind: videos, station files and the truth."""

from windcam.sim.config import SimConfig
from windcam.sim.run import SimResult, read_truth, run_sim

__all__ = ["SimConfig", "SimResult", "read_truth", "run_sim"]
