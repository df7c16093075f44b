"""Detections: boxes of one frame as a small validated dataclass of arrays.

Indexable like numpy (integer, slice, boolean mask, index array), so post-processing reads
as array code::

    >>> import numpy as np
    >>> d = Detections(np.array([[0, 0, 10, 20], [5, 5, 8, 9]], float), np.array([0.9, 0.2]))
    >>> len(d[d.confidence >= 0.35])
    1
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Detections"]


def _as_float32(a: object, shape_tail: tuple[int, ...], name: str) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float32)
    if arr.size == 0:
        arr = arr.reshape((0, *shape_tail))
    if arr.ndim != 1 + len(shape_tail) or arr.shape[1:] != shape_tail:
        want = "(n, " + ", ".join(map(str, shape_tail)) + ")" if shape_tail else "(n,)"
        raise ValueError(f"Detections.{name} must have shape {want}, got {arr.shape}")
    return arr


@dataclass(frozen=True)
class Detections:
    """Boxes found in one frame.

    Attributes
    ----------
    xyxy : ndarray, shape (n, 4), float32
        Corners ``x1, y1, x2, y2`` in pixels of the frame (not of a letterboxed input).
    confidence : ndarray, shape (n,), float32
        Detector confidence in [0, 1].
    track_id : ndarray, shape (n,), int64, optional
        Track ids once a tracker has assigned them.
    """

    xyxy: np.ndarray
    confidence: np.ndarray
    track_id: np.ndarray | None = field(default=None)

    def __post_init__(self) -> None:
        xyxy = _as_float32(self.xyxy, (4,), "xyxy")
        conf = _as_float32(self.confidence, (), "confidence")
        if len(conf) != len(xyxy):
            raise ValueError(f"Detections: {len(xyxy)} boxes but {len(conf)} confidences")
        if len(xyxy) and not np.all(np.isfinite(xyxy)):
            raise ValueError("Detections.xyxy holds NaN or infinite coordinates")
        if len(xyxy) and np.any(xyxy[:, 2:] < xyxy[:, :2]):
            raise ValueError("Detections.xyxy must have x2 >= x1 and y2 >= y1")
        object.__setattr__(self, "xyxy", xyxy)
        object.__setattr__(self, "confidence", conf)
        if self.track_id is not None:
            ids = np.asarray(self.track_id, dtype=np.int64).reshape(-1)
            if len(ids) != len(xyxy):
                raise ValueError(f"Detections: {len(xyxy)} boxes but {len(ids)} track ids")
            object.__setattr__(self, "track_id", ids)

    @classmethod
    def empty(cls) -> Detections:
        """No boxes.

        Returns
        -------
        Detections
            Length 0: ``xyxy`` (0, 4) and ``confidence`` (0,), float32; no track ids.
        """
        return cls(np.zeros((0, 4), np.float32), np.zeros(0, np.float32))

    def __len__(self) -> int:
        return len(self.xyxy)

    def __getitem__(self, index: int | slice | np.ndarray | list) -> Detections:
        if isinstance(index, (int, np.integer)):
            index = [int(index)]
        ids = None if self.track_id is None else self.track_id[index]
        return Detections(self.xyxy[index], self.confidence[index], ids)

    @property
    def area(self) -> np.ndarray:
        """Box areas, pixels², shape (n,)."""
        wh = self.xyxy[:, 2:] - self.xyxy[:, :2]
        return wh[:, 0] * wh[:, 1]

    @property
    def center(self) -> np.ndarray:
        """Box centres ``(x, y)``, pixels, shape (n, 2)."""
        return (self.xyxy[:, :2] + self.xyxy[:, 2:]) / 2

    def with_track_id(self, track_id: np.ndarray) -> Detections:
        """The same boxes carrying ``track_id``.

        Parameters
        ----------
        track_id : ndarray, shape (n,), int
            One id per box (stored as int64).

        Returns
        -------
        Detections
            A new instance; this one is unchanged.

        Raises
        ------
        ValueError
            ``track_id`` does not hold one id per box.
        """
        return Detections(self.xyxy, self.confidence, track_id)
