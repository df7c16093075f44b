import numpy as np
import pytest

from windcam.detect import Detections
from windcam.detect.metrics import IOU_THRESHOLDS, detection_metrics, match_tp


def _boxes(rng, n):
    xy = rng.uniform(0, 500, (n, 2))
    wh = rng.uniform(20, 80, (n, 2))
    return np.concatenate([xy, xy + wh], axis=1)


def test_perfect_detections_score_one():
    rng = np.random.default_rng(1)
    truths = [_boxes(rng, 3) for _ in range(4)]
    preds = [Detections(t, np.full(len(t), 0.9)) for t in truths]
    m = detection_metrics(preds, truths)
    # Ultralytics' 101-point interpolation ends at precision 0 beyond the last recall, so a
    # perfect detector scores 0.995 there too
    assert m["map50"] == pytest.approx(0.995) and m["map50_95"] == pytest.approx(0.995)
    assert m["precision"] == 1.0 and m["recall"] == 1.0


def test_each_truth_is_matched_once():
    truth = np.array([[0, 0, 10, 10]], float)
    pred = np.array([[0, 0, 10, 10], [0, 0, 10, 10.5]], float)
    tp = match_tp(pred, truth)
    assert tp[:, 0].tolist() == [True, False]
    # a box shifted by 2 px of 10 has IoU 8/12 = 0.67: a hit at 0.5–0.65, a miss above
    tp = match_tp(np.array([[2, 0, 12, 10]], float), truth)
    assert tp[0].tolist() == (IOU_THRESHOLDS <= 0.66).tolist()


def test_agrees_with_ultralytics_ap(rng=np.random.default_rng(7)):
    from windcam._offline import ultralytics_offline

    ultralytics_offline()
    from ultralytics.utils.metrics import ap_per_class

    truths, preds = [], []
    for _ in range(30):
        t = _boxes(rng, int(rng.integers(0, 5)))
        jitter = t + rng.normal(0, 6, t.shape)
        extra = _boxes(rng, int(rng.integers(0, 3)))
        p = np.concatenate([jitter[rng.random(len(t)) < 0.8], extra])
        p[:, 2:] = np.maximum(p[:, 2:], p[:, :2] + 1)
        truths.append(t)
        preds.append(Detections(p, rng.uniform(0.05, 1, len(p))))
    ours = detection_metrics(preds, truths)
    tp = np.concatenate([match_tp(p.xyxy, t) for p, t in zip(preds, truths, strict=True)])
    conf = np.concatenate([p.confidence for p in preds])
    n_true = sum(len(t) for t in truths)
    result = ap_per_class(tp, conf, np.zeros(len(conf)), np.zeros(n_true))
    ap = result[5]  # (classes, 10 IoU thresholds)
    assert ours["map50"] == pytest.approx(float(ap[0, 0]), abs=1e-3)
    assert ours["map50_95"] == pytest.approx(float(ap[0].mean()), abs=1e-3)


def test_false_positives_lower_precision_not_recall():
    truth = [np.array([[0, 0, 10, 10]], float)]
    pred = [Detections([[0, 0, 10, 10], [50, 50, 60, 60]], [0.9, 0.95])]
    m = detection_metrics(pred, truth)
    assert m["recall"] == 1.0 and m["precision"] == 0.5
    assert m["map50"] < 1.0
    with pytest.raises(ValueError, match="frames"):
        detection_metrics(pred, truth * 2)
