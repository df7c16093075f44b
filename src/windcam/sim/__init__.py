"""Synthetic tree scenes with known wind: videos, station files and the truth."""

from windcam.sim.config import SimConfig
from windcam.sim.run import SimResult, run_sim

__all__ = ["SimConfig", "SimResult", "run_sim"]
