import json

import av
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.conftest import DATA, fixture_path
from windcam.detect import DetectConfig, open_detector
from windcam.detect.boxes import iou_matrix
from windcam.detect.vegetation import VegetationDetector, foliage_mask, row_contrast


@pytest.fixture(scope="module")
def tree_frames():
    with av.open(str(fixture_path(DATA / "video" / "tree_window.mp4"))) as c:
        return [f.to_ndarray(format="bgr24") for f in c.decode(video=0)]


def _hand_box():
    return np.array([json.loads(fixture_path(DATA / "video" / "tree_window_box.json").read_text())["xyxy"]], float)


def test_finds_the_real_tree_in_90_percent_of_frames(tree_frames):
    found = [d for d in open_detector("vegetation").detect(tree_frames)]
    hits = [len(d) and iou_matrix(d.xyxy, _hand_box()).max() >= 0.5 for d in found]
    assert np.mean(hits) >= 0.9
    # one crown, not one per branch: at most two boxes in nine frames of ten
    assert np.mean([len(d) <= 2 for d in found]) >= 0.9


def _scene(rng, crowns, *, ground=True):
    """Sky gradient, grass below a horizon at row 120, and leafy discs (the crowns)."""
    h, w = 180, 320
    img = np.zeros((h, w, 3), np.uint8)
    img[:] = np.linspace(235, 200, h)[:, None, None].astype(np.uint8) * np.array([1.0, 0.85, 0.75])
    if ground:
        img[120:] = (40, 110, 60)
    yy, xx = np.mgrid[:h, :w]
    for cx, cy, r in crowns:
        disc = (xx - cx) ** 2 + (yy - cy) ** 2 < r**2
        leaves = rng.integers(0, 60, (h, w, 1))
        img[disc] = (np.array([30, 120, 50]) + leaves)[disc].clip(0, 255)
    img = (img + rng.normal(0, 1.5, img.shape)).clip(0, 255).astype(np.uint8)
    return img


def test_separate_crowns_give_one_box_each_and_the_ground_none():
    rng = np.random.default_rng(3)
    crowns = [(60, 80, 25), (160, 70, 30), (260, 85, 22)]
    img = _scene(rng, crowns)
    det = VegetationDetector(DetectConfig()).detect([img])[0]
    truth = np.array([[x - r, y - r, x + r, y + r] for x, y, r in crowns], float)
    assert len(det) == 3
    assert (iou_matrix(det.xyxy, truth).max(axis=1) > 0.7).all()
    mask, horizon = foliage_mask(img, DetectConfig().vegetation)
    # the lowest smooth sky pixel: a few rows above the edge, whose texture rings it
    assert horizon is not None and 108 <= np.median(horizon) <= 120
    assert mask[130:].mean() < 0.02  # grass is ground, not crown


def test_sky_alone_has_no_crowns():
    rng = np.random.default_rng(4)
    img = _scene(rng, [], ground=False)
    assert len(VegetationDetector().detect([img])[0]) == 0


def _landscape(rng, crowns, *, field=(70, 170, 190)):
    """Sky, a pale haze band, dark wavy hills and a field (yellow by default) in bands, and
    pale mint crowns standing across them (the look of the simulator's phase2 scenes)."""
    h, w = 180, 320
    yy, xx = np.mgrid[:h, :w]
    img = np.zeros((h, w, 3), np.float32)
    img[:] = np.linspace(225, 190, h)[:, None, None] * np.array([1.0, 0.85, 0.7])  # BGR: pale blue sky
    crest = 104 + 3 * np.sin(xx / 23.0)
    img[(yy >= 96) & (yy < crest)] = (215, 220, 222)  # haze
    img[(yy >= crest) & (yy < 116)] = (95, 105, 70)  # hills
    img[yy >= 116] = field
    for cx, cy, rx, ry in crowns:
        crown = ((xx - cx) / rx) ** 2 + ((yy - cy) / ry) ** 2 < 1
        leaves = rng.normal(0, 12, (h, w, 1))
        img[crown] = (np.array([165.0, 200.0, 150.0]) + leaves)[crown]
    return (img + rng.normal(0, 2.0, img.shape)).clip(0, 255).astype(np.uint8)


def test_landscape_crowns_in_front_of_haze_and_hills_are_found():
    rng = np.random.default_rng(5)
    crowns = [(50, 98, 16, 24), (140, 104, 14, 20), (235, 95, 20, 28)]
    img = _landscape(rng, crowns)
    det = VegetationDetector(DetectConfig()).detect([img])[0]
    truth = np.array([[x - rx, y - ry, x + rx, y + ry] for x, y, rx, ry in crowns], float)
    # the three most confident boxes are the three crowns: no haze, hill or field box outranks them
    top = det.xyxy[np.argsort(-det.confidence)[:3]]
    assert (iou_matrix(truth, top).max(axis=1) > 0.7).all()


def test_row_contrast_is_low_on_the_bands_and_high_on_a_crown():
    rng = np.random.default_rng(6)
    crowns = [(160, 100, 18, 26)]
    img = _landscape(rng, crowns)
    v = DetectConfig().vegetation
    rc = row_contrast(img, v)
    contrast, greener = rc.contrast, rc.greener
    yy, xx = np.mgrid[:img.shape[0], :img.shape[1]]
    cx, cy, rx, ry = crowns[0]
    inside = ((xx - cx) / (rx - 3)) ** 2 + ((yy - cy) / (ry - 3)) ** 2 < 1
    outside = ((xx - cx) / (rx + 3)) ** 2 + ((yy - cy) / (ry + 3)) ** 2 > 1
    # the crest rises and falls by 3 rows, within row_span_px: sky, haze, hills and field all
    # sit close to a background of their own rows
    assert np.percentile(contrast[outside], 99) < v.contrast_min
    assert np.median(contrast[inside]) > 2 * v.contrast_min
    assert (greener[inside] > 0).mean() > 0.95


def test_a_crown_in_front_of_greener_grass_grows_into_its_lower_half():
    rng = np.random.default_rng(7)
    crowns = [(160, 112, 20, 30)]  # rows 82-142: more than half of it in front of the grass
    img = _landscape(rng, crowns, field=(50, 150, 60))  # grass greener than the pale crown
    truth = np.array([[140, 82, 180, 142]], float)
    v = DetectConfig().vegetation

    def top_box(cfg):
        det = VegetationDetector(DetectConfig(vegetation=cfg)).detect([img])[0]
        return det.xyxy[np.argsort(-det.confidence)[:1]]

    grown = top_box(v)
    assert abs(grown[0, 3] - 142) <= 4 and iou_matrix(truth, grown).max() > 0.65
    # the lower half is not greener than the grass: without growing, the box ends at the grass
    assert top_box(v.model_copy(update={"grow_colour_dist": 0.0}))[0, 3] < 125


def test_overlapping_crowns_of_two_colours_are_offered_apart():
    rng = np.random.default_rng(8)
    img = _landscape(rng, [(140, 92, 18, 28)])
    yy, xx = np.mgrid[:img.shape[0], :img.shape[1]]
    front = ((xx - 172) / 24) ** 2 + ((yy - 98) / 26) ** 2 < 1  # a darker crown in front of the pale one
    img[front] = (np.array([70.0, 140.0, 80.0]) + rng.normal(0, 8, (front.sum(), 1))).clip(0, 255)
    ys, xs = np.nonzero((((xx - 140) / 18) ** 2 + ((yy - 92) / 28) ** 2 < 1) & ~front)
    truth = np.array([[xs.min(), ys.min(), xs.max() + 1, ys.max() + 1], [148, 72, 196, 124]], float)

    def matched(cfg):
        det = VegetationDetector(DetectConfig(vegetation=cfg, conf_threshold=0.05)).detect([img])[0]
        return iou_matrix(truth, det.xyxy).max(axis=1)

    v = DetectConfig().vegetation
    assert (matched(v) > 0.8).all()
    # one region holds both: without its colour parts neither crown is boxed alone
    assert (matched(v.model_copy(update={"colour_split_weight": 0.0})) < 0.5).all()


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(32, 3840), st.integers(24, 2160), st.sampled_from(["green", "noise", "sky", "black", "split"]),
       st.integers(0, 2**16))
def test_never_crashes_whatever_the_frame_size(w, h, kind, seed):
    """Any size from 32×24 to 4K, frames filled with foliage, noise, sky or nothing (a frame
    filled with foliage once crashed the watershed: its distance transform had no edge)."""
    rng = np.random.default_rng(seed)
    img = np.zeros((h, w, 3), np.uint8)
    if kind == "green":
        img[:] = (40, 150, 60)
        img += rng.integers(0, 40, (h, w, 1), dtype=np.uint8)
    elif kind == "noise":
        img = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    elif kind == "sky":
        img[:] = (230, 200, 170)
    elif kind == "split":
        img[: h // 2] = (230, 200, 170)
        img[h // 2:] = (40, 150, 60)
    found = VegetationDetector(DetectConfig()).detect([img])[0]
    assert len(found) <= DetectConfig().max_det
    if len(found):
        assert (found.xyxy[:, :2] >= 0).all() and (found.xyxy[:, 2] <= w).all() and (found.xyxy[:, 3] <= h).all()


def test_a_crown_filling_a_small_frame_is_one_crown():
    """A webcam on one tree: foliage to every edge of a 160×120 frame is one whole-frame
    crown (it raised 'Maximum allowed dimension exceeded' before)."""
    rng = np.random.default_rng(8)
    img = (np.array([40, 140, 60]) + rng.integers(0, 50, (120, 160, 1))).clip(0, 255).astype(np.uint8)
    found = VegetationDetector(DetectConfig()).detect([img])[0]
    assert len(found) >= 1
    best = found.xyxy[np.argmax(found.confidence)]
    assert iou_matrix(best[None], np.array([[0, 0, 160, 120]], float))[0, 0] > 0.8
