"""A site calibration: a monotone map from one motion model's per-tree readings to the
station, km/h.

Two kinds, both stored as knots:

- ``isotonic`` (default): isotonic regression (``sklearn.isotonic.IsotonicRegression``,
  increasing, ≥ 0), a knot per distinct reading; it follows any monotone curve, and needs
  many distinct station values to do so.
- ``scale``: station = k × reading with the k of least absolute error (the median
  regression through the origin, ``sklearn.linear_model.QuantileRegressor``), two knots
  (0 → 0 and the largest fitted reading → k times it); one number, for a site with few fit
  days (ten days of short recordings hold about ten station hours).

Applied by linear interpolation between the knots and held at the end values outside
them, so a reading beyond anything seen at calibration maps to the calibration's last
value instead of an extrapolation.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from windcam.errors import CalibrationError

__all__ = ["FORMAT", "KINDS", "Calibration", "fit_calibration", "load_calibration"]

FORMAT = "windcam-calibration/1"
#: The kinds of map ``fit_calibration`` fits.
KINDS = ("isotonic", "scale")


@dataclass(frozen=True, eq=False)
class Calibration:
    """Knots ``reading_kmh`` (k,) increasing → ``station_kmh`` (k,) non-decreasing, for the
    motion model ``model_id`` (:func:`windcam.models.checkpoint.header_digest`); ``info``:
    how it was fitted (days, counts, the held-out scores)."""

    reading_kmh: np.ndarray
    station_kmh: np.ndarray
    model_id: str
    info: dict[str, Any] = field(default_factory=dict)
    kind: str = "isotonic"

    def __post_init__(self) -> None:
        x, y = np.asarray(self.reading_kmh, float), np.asarray(self.station_kmh, float)
        if x.ndim != 1 or x.shape != y.shape or x.size < 1:
            raise CalibrationError(f"calibration knots must be two equal 1-D arrays, got {x.shape} and {y.shape}")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise CalibrationError("calibration knots must be finite")
        if np.any(np.diff(x) <= 0) or np.any(np.diff(y) < 0):
            raise CalibrationError("calibration knots must increase (readings) and not decrease (station)")
        object.__setattr__(self, "reading_kmh", x)
        object.__setattr__(self, "station_kmh", y)

    def __call__(self, wind_kmh: np.ndarray) -> np.ndarray:
        """Calibrated readings, same shape; NaN stays NaN."""
        w = np.asarray(wind_kmh, float)
        return np.where(np.isfinite(w), np.interp(w, self.reading_kmh, self.station_kmh), np.nan)

    @property
    def scale(self) -> float | None:
        """k of a ``scale`` calibration (station = k × reading); None for an isotonic one."""
        return float(self.station_kmh[-1] / self.reading_kmh[-1]) if self.kind == "scale" else None

    def to_dict(self) -> dict[str, Any]:
        return {"format": FORMAT, "kind": self.kind, "model_id": self.model_id,
                "reading_kmh": [round(float(v), 4) for v in self.reading_kmh],
                "station_kmh": [round(float(v), 4) for v in self.station_kmh], **self.info}


def fit_calibration(reading_kmh: np.ndarray, station_kmh: np.ndarray, *, model_id: str,
                    info: dict[str, Any] | None = None, kind: str = "isotonic") -> Calibration:
    """The map of readings (n,) km/h onto station winds (n,) km/h: ``kind`` ``isotonic``
    or ``scale`` (see the module's text)."""
    x, y = np.asarray(reading_kmh, float), np.asarray(station_kmh, float)
    ok = np.isfinite(x) & np.isfinite(y)
    if np.unique(x[ok]).size < 2:
        raise CalibrationError(f"a calibration needs readings of at least two different values; got {ok.sum()} "
                               "readings" + (f", all {x[ok][0]:.1f} km/h" if ok.any() else ""))
    if kind == "scale":
        return Calibration(*_scale_knots(x[ok], y[ok]), model_id, dict(info or {}), kind="scale")
    if kind != "isotonic":
        raise CalibrationError(f"calibration kind {kind!r}: expected one of {', '.join(KINDS)}")
    from sklearn.isotonic import IsotonicRegression

    iso = IsotonicRegression(increasing=True, y_min=0.0, out_of_bounds="clip").fit(x[ok], y[ok])
    knots_x, knots_y = np.asarray(iso.X_thresholds_, float), np.asarray(iso.y_thresholds_, float)
    keep = np.concatenate([[True], np.diff(knots_x) > 0])  # one knot per reading value
    return Calibration(knots_x[keep], np.maximum.accumulate(knots_y[keep]), model_id, dict(info or {}))


def _scale_knots(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Knots (0, max x) → (0, k · max x) of the least-absolute-error line through the origin."""
    from sklearn.linear_model import QuantileRegressor

    top = float(x.max())
    if top <= 0:
        raise CalibrationError("a scale calibration needs readings above 0 km/h; every fitted reading is 0")
    k = float(QuantileRegressor(quantile=0.5, alpha=0.0, fit_intercept=False, solver="highs")
              .fit(x[:, None], y).coef_[0])
    if not k > 0:
        raise CalibrationError(f"the station does not rise with the readings (scale {k:.3g}); a scale "
                               "calibration needs readings that grow with the station's wind")
    return np.array([0.0, top]), np.array([0.0, k * top])


def read_json(path: Path, *, missing: str, unreadable: str) -> Any:
    """The JSON document at ``path``, or a :class:`CalibrationError` saying ``missing`` (no
    such file) or ``unreadable`` (with why)."""
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise CalibrationError(missing) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise CalibrationError(f"{unreadable}: {exc}") from None


def load_calibration(path: str | Path) -> Calibration:
    """A ``windcam calibrate`` file."""
    path = Path(path)
    doc = read_json(path, missing=f"calibration file {path} does not exist",
                    unreadable=f"{path} is not a calibration file (windcam calibrate writes one)")
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise CalibrationError(f"{path} is not a calibration file: expected format {FORMAT!r}, found "
                               f"{doc.get('format') if isinstance(doc, dict) else type(doc).__name__!r}")
    info = {k: v for k, v in doc.items() if k not in ("format", "kind", "model_id", "reading_kmh", "station_kmh")}
    info["path"] = str(path)
    kind = doc.get("kind", "isotonic")
    if kind not in KINDS:
        raise CalibrationError(f"{path}: calibration kind {kind!r} is not one of {', '.join(KINDS)}")
    try:
        return Calibration(np.asarray(doc["reading_kmh"], float), np.asarray(doc["station_kmh"], float),
                           str(doc["model_id"]), info, kind=kind)
    except (KeyError, TypeError, ValueError) as exc:
        raise CalibrationError(f"{path}: a damaged calibration file ({exc})") from None
