"""Training (SPEC §3): configs, the clip loader, the loop and the grid search.

``windcam.train.config`` and ``windcam.train.data`` import no torch; the loop needs the
``[train]`` extra.
"""

from windcam.train.config import GRID_TABLE_A3, GridConfig, TrainConfig

__all__ = ["GRID_TABLE_A3", "GridConfig", "TrainConfig", "run_grid", "train"]


def train(*args, **kwargs):  # lazy: torch only when training
    from windcam.train.loop import train as _train

    return _train(*args, **kwargs)


def run_grid(*args, **kwargs):
    from windcam.train.grid import run_grid as _run_grid

    return _run_grid(*args, **kwargs)
