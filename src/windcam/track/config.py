"""SORT's settings: the one owner of its defaults (Bewley et al. 2016's 1 / 3 / 0.3)."""

from __future__ import annotations

from pydantic import Field

from windcam.config import StageConfig

__all__ = ["SortConfig", "sort_default"]


class SortConfig(StageConfig):
    """SORT within a segment (Bewley et al. 2016 defaults)."""

    max_age: int = Field(1, ge=0, le=100, description="Frames a track survives unmatched.")
    min_hits: int = Field(3, ge=0, le=100, description="Matches before a track is reported.")
    iou_threshold: float = Field(0.3, ge=0, le=1, description="Minimum IoU of a match.")


def sort_default(name: str):  # -> int | float
    """The default of SORT setting ``name`` (:class:`SortConfig`).

    Parameters
    ----------
    name : str
        ``"max_age"``, ``"min_hits"`` or ``"iou_threshold"``.

    Returns
    -------
    int or float
        The field's default: frames for ``max_age`` and ``min_hits``, an IoU for
        ``iou_threshold``.

    Raises
    ------
    KeyError
        ``name`` is not a field of :class:`SortConfig`.
    """
    return SortConfig.model_fields[name].default
