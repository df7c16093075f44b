"""Detection metrics: mAP@50, mAP@50-95, precision and recall over a set of frames.

One evaluator for every backend (``yolo``, ``onnx``, ``vegetation``), so their numbers
compare. Matching and AP follow the COCO / Ultralytics convention: per IoU threshold, each
ground-truth box is matched at most once, to the highest-IoU prediction; AP is the area
under the precision envelope sampled at 101 recall points.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from windcam.detect.boxes import iou_matrix
from windcam.detect.config import DetectConfig
from windcam.detect.detections import Detections

__all__ = ["IOU_THRESHOLDS", "detection_metrics", "match_tp"]

#: 0.50, 0.55, …, 0.95
IOU_THRESHOLDS = np.round(np.linspace(0.5, 0.95, 10), 2)


def match_tp(pred_xyxy: np.ndarray, true_xyxy: np.ndarray, thresholds: np.ndarray = IOU_THRESHOLDS) -> np.ndarray:
    """True-positive flags for one frame's predictions.

    Per IoU threshold, each true box is matched at most once, to the prediction with the
    highest IoU at or above the threshold, and each prediction at most once. Predictions
    compete by IoU alone (confidence plays no part here).

    Parameters
    ----------
    pred_xyxy : ndarray, shape (n_pred, 4)
        Predicted boxes ``x1, y1, x2, y2``, px.
    true_xyxy : ndarray, shape (m, 4)
        True boxes, in the same pixels.
    thresholds : ndarray, shape (n_thresholds,), optional
        IoU thresholds. Default :data:`IOU_THRESHOLDS` (0.50, 0.55, …, 0.95).

    Returns
    -------
    ndarray, shape (n_pred, n_thresholds), bool
        True where the prediction matches a true box at that threshold.
    """
    tp = np.zeros((len(pred_xyxy), len(thresholds)), bool)
    if not len(pred_xyxy) or not len(true_xyxy):
        return tp
    iou = iou_matrix(pred_xyxy, true_xyxy)
    for j, t in enumerate(thresholds):
        pi, ti = np.nonzero(iou >= t)
        if not len(pi):
            continue
        order = np.argsort(-iou[pi, ti], kind="stable")
        pi, ti = pi[order], ti[order]
        _, first_t = np.unique(ti, return_index=True)  # each truth once, at its best IoU
        pi, ti = pi[first_t], ti[first_t]
        order = np.argsort(-iou[pi, ti], kind="stable")
        _, first_p = np.unique(pi[order], return_index=True)  # each prediction once
        tp[pi[order][first_p], j] = True
    return tp


def _ap(recall: np.ndarray, precision: np.ndarray) -> float:
    # precision falls to 0 just beyond the last recall reached (not linearly towards recall 1)
    r = np.concatenate([[0.0], recall, [recall[-1] if len(recall) else 1.0], [1.0]])
    p = np.concatenate([[1.0], precision, [0.0], [0.0]])
    p = np.flip(np.maximum.accumulate(np.flip(p)))
    x = np.linspace(0, 1, 101)
    return float(np.trapezoid(np.interp(x, r, p), x))


def detection_metrics(preds: Sequence[Detections], truths: Sequence[np.ndarray], *,
                      conf_threshold: float = DetectConfig.model_fields["conf_threshold"].default
                      ) -> dict[str, float]:
    """Score detections against ground truth over many frames.

    Parameters
    ----------
    preds : sequence of Detections
        Per frame, every box the detector gives (run it with a low confidence threshold, e.g.
        0.001, so the precision-recall curve is complete).
    truths : sequence of ndarray, shape (m_i, 4)
        Per frame, the true boxes xyxy in the same pixels.
    conf_threshold : float
        Confidence at which ``precision`` and ``recall`` are reported (the detector's
        operating point; default :class:`~windcam.detect.config.DetectConfig`'s, the seed's).

    Returns
    -------
    dict
        ``map50``, ``map50_95``, ``precision``, ``recall`` (IoU 0.5, at ``conf_threshold``),
        ``frames``, ``boxes`` (true boxes), ``predictions``.
    """
    if len(preds) != len(truths):
        raise ValueError(f"{len(preds)} frames of predictions but {len(truths)} of ground truth")
    n_true = sum(len(t) for t in truths)
    tps = [match_tp(p.xyxy, t) for p, t in zip(preds, truths, strict=True)]
    tp = np.concatenate(tps) if tps else np.zeros((0, len(IOU_THRESHOLDS)), bool)
    conf = np.concatenate([p.confidence for p in preds]) if preds else np.zeros(0)
    order = np.argsort(-conf, kind="stable")
    tp, conf = tp[order], conf[order]
    ctp = np.cumsum(tp, axis=0)
    cfp = np.cumsum(~tp, axis=0)
    recall = ctp / max(n_true, 1)
    precision = ctp / np.maximum(ctp + cfp, 1)
    aps = np.array([_ap(recall[:, j], precision[:, j]) for j in range(tp.shape[1])]) if len(tp) else np.zeros(10)
    at = conf >= conf_threshold
    n_at = int(at.sum())
    tp50 = int(tp[at, 0].sum())
    return {
        "map50": float(aps[0]) if n_true else 0.0,
        "map50_95": float(aps.mean()) if n_true else 0.0,
        "precision": tp50 / n_at if n_at else 0.0,
        "recall": tp50 / n_true if n_true else 0.0,
        "frames": len(preds), "boxes": n_true, "predictions": int(len(conf)),
    }
