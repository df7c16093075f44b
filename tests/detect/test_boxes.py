import numpy as np
import pytest

from windcam.detect.boxes import iou_matrix, letterbox, nms, rect_shape


def test_iou_known_values():
    a = np.array([[0, 0, 10, 10]])
    b = np.array([[0, 0, 10, 10], [5, 0, 15, 10], [20, 20, 30, 30], [0, 0, 0, 0]])
    assert iou_matrix(a, b)[0].tolist() == pytest.approx([1.0, 50 / 150, 0.0, 0.0])
    assert iou_matrix(np.zeros((0, 4)), b).shape == (0, 4)


def test_rect_shape_pads_short_side_to_stride():
    assert rect_shape(720, 1280, 640) == (384, 640)
    assert rect_shape(1080, 1920, 640) == (384, 640)
    assert rect_shape(240, 320, 640) == (480, 640)
    assert rect_shape(720, 1280, 640, rect=False) == (640, 640)


def test_letterbox_maps_boxes_back_to_the_frame():
    rng = np.random.default_rng(0)
    frame = rng.integers(0, 255, (720, 1280, 3), dtype=np.uint8)
    img, lb = letterbox(frame, (384, 640))
    assert img.shape == (384, 640, 3)
    assert (img[:12] == 114).all() and (img[-12:] == 114).all()  # 360 rows of image, centred
    frame_box = np.array([[100.0, 200.0, 300.0, 500.0]])
    input_box = frame_box * lb.gain + [lb.pad_x, lb.pad_y, lb.pad_x, lb.pad_y]
    assert lb.to_frame(input_box, 720, 1280) == pytest.approx(frame_box)
    # boxes reaching into the padding are clipped to the frame
    assert lb.to_frame(np.array([[-5.0, 0.0, 700.0, 384.0]]), 720, 1280).tolist() == [[0, 0, 1280, 720]]


def test_nms_keeps_the_best_of_overlapping_boxes():
    boxes = np.array([[0, 0, 10, 10], [1, 1, 10, 10], [20, 20, 30, 30], [0, 0, 10, 10]])
    scores = np.array([0.8, 0.9, 0.7, 0.3])
    assert nms(boxes, scores, iou_threshold=0.5, score_threshold=0.35).tolist() == [1, 2]
    # at a loose IoU threshold the overlapping pair both survive
    assert nms(boxes, scores, iou_threshold=0.9, score_threshold=0.35).tolist() == [1, 0, 2]
    assert nms(np.zeros((0, 4)), np.zeros(0), iou_threshold=0.5, score_threshold=0.1).tolist() == []
