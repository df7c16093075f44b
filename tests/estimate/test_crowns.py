"""The crown map of a still camera: crowns voted from detections over a window of frames."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from windcam.detect.boxes import iou_matrix
from windcam.detect.detections import Detections
from windcam.errors import ConfigError
from windcam.estimate.config import CrownMapConfig
from windcam.estimate.crowns import (
    Crown,
    CrownMap,
    carry_ids,
    crown_confidence,
    crown_map,
    given_crowns,
    parse_boxes,
    view_cuts,
    window_bounds,
)

CFG = CrownMapConfig()
TRUTH = np.array([[20, 30, 120, 150], [200, 40, 300, 160], [400, 60, 470, 170]], float)


def _frames(rng, n, presence, conf, *, jitter=3.0, false_per_frame=2):
    """n frames of detections of the TRUTH crowns, each found with probability presence[i]
    at confidence conf[i] ± 0.05, boxes jittered by ``jitter`` px, plus random false boxes."""
    out = []
    for _ in range(n):
        boxes, confs = [], []
        for box, p, c in zip(TRUTH, presence, conf, strict=True):
            if rng.random() < p:
                boxes.append(box + rng.normal(0, jitter, 4))
                confs.append(np.clip(c + rng.normal(0, 0.05), 0.05, 0.99))
        for _ in range(false_per_frame):
            x, y = rng.uniform(0, 560), rng.uniform(0, 300)
            boxes.append([x, y, x + rng.uniform(10, 60), y + rng.uniform(10, 60)])
            confs.append(rng.uniform(0.05, 0.3))
        b = np.array(boxes, float).reshape(-1, 4)
        b[:, 2:] = np.maximum(b[:, 2:], b[:, :2] + 1)
        out.append(Detections(b, confs))
    return out


def test_confidence_of_a_steady_crown_and_its_independence_of_the_window_length():
    for p in (0.2, 0.35, 0.6, 0.9):
        for n in (10, 40, 400):
            assert crown_confidence(np.full(n, p), evidence_share=0.5) == pytest.approx(1 - (1 - p) ** 2)
    half = np.r_[np.full(50, 0.4), np.zeros(50)]
    assert crown_confidence(half, evidence_share=0.5) == pytest.approx(0.4)
    assert crown_confidence(np.zeros(30), evidence_share=0.5) == 0.0
    # more steady evidence never lowers it
    assert crown_confidence(np.full(20, 0.3), evidence_share=0.5) > crown_confidence(
        np.r_[np.full(10, 0.3), np.zeros(10)], evidence_share=0.5)


def test_steady_crowns_are_kept_in_their_boxes_and_the_rest_dropped():
    rng = np.random.default_rng(4)
    dets = _frames(rng, 60, presence=(0.95, 0.8, 0.3), conf=(0.7, 0.3, 0.8))
    m = crown_map(dets, frame_wh=(640, 360), cfg=CFG, nms_iou=0.5, conf_threshold=0.35)
    assert len(m) == 2 and m.still and m.surveyed == 60
    boxes = np.array([c.xyxy for c in m.crowns])
    assert (np.diag(iou_matrix(boxes, TRUTH[:2])) > 0.9).all()
    assert [c.crown_id for c in m.crowns] == [1, 2]  # left to right
    first, second = m.crowns
    assert first.share == pytest.approx(0.95, abs=0.08) and second.share == pytest.approx(0.8, abs=0.12)
    assert first.confidence > 0.85  # seen at 0.7 in nearly every frame
    assert 0.35 < second.confidence < 0.6  # 0.3 in four frames of five: below the seed's threshold, kept here
    # a larger share keeps only the steadiest
    strict = crown_map(dets, frame_wh=(640, 360), cfg=CrownMapConfig(min_share=0.8), nms_iou=0.5,
                       conf_threshold=0.35)
    assert len(strict) == 1


def test_the_detectors_alternative_boxes_for_one_crown_give_one_crown():
    rng = np.random.default_rng(5)
    inner = TRUTH[0] + np.array([5, 5, -8, -10])  # IoU with the whole crown ≈ 0.8
    dets = [Detections(np.stack([TRUTH[0] + rng.normal(0, 2, 4), inner + rng.normal(0, 2, 4)]), [0.6, 0.4])
            for _ in range(30)]
    m = crown_map(dets, frame_wh=(640, 360), cfg=CFG, nms_iou=0.5, conf_threshold=0.35)
    assert len(m) == 1 and iou_matrix(np.array([m.crowns[0].xyxy]), TRUTH[:1])[0, 0] > 0.9


def test_crowns_crossing_the_frame_make_no_still_map():
    """A moving camera: every crown drifts across the frame; none stays in one box."""
    dets = []
    for k in range(60):
        x = (k * 12.0) % 600
        dets.append(Detections([[x, 50, x + 80, 170], [(x + 300) % 600, 40, (x + 300) % 600 + 60, 150]], [0.8, 0.7]))
    m = crown_map(dets, frame_wh=(680, 360), cfg=CFG, nms_iou=0.5, conf_threshold=0.35)
    assert not m.still and m.held_share < 0.5


def test_ids_carry_from_window_to_window():
    a = CrownMap((Crown(1, (0, 0, 50, 50), 0.9), Crown(2, (100, 0, 150, 50), 0.8)), (200, 100))
    b = CrownMap((Crown(1, (98, 2, 151, 49), 0.8), Crown(2, (160, 0, 190, 40), 0.5)), (200, 100), 3, 5)
    carried = carry_ids(a, b, match_iou=0.3, next_id=3)
    assert [c.crown_id for c in carried.crowns] == [2, 3]
    assert carried.first_segment == 3 and carried.crowns[0].xyxy == (98, 2, 151, 49)


def test_a_change_of_view_is_a_cut_and_a_covered_lens_is_not():
    rng = np.random.default_rng(6)
    scene_a, scene_b = rng.uniform(0, 255, (24, 32)), rng.uniform(0, 255, (24, 32))
    thumbs = [scene_a + rng.normal(0, 5, (24, 32)) for _ in range(5)] + [scene_b + rng.normal(0, 5, (24, 32))
                                                                          for _ in range(5)]
    thumbs += [np.full((24, 32), 3.0)] * 3
    cuts = view_cuts(thumbs, min_corr=0.5)
    assert np.flatnonzero(cuts).tolist() == [4]


def test_windows_split_at_cuts_and_into_equal_parts():
    assert window_bounds(7, per_window=11) == [(0, 6)]
    assert window_bounds(25, per_window=11) == [(0, 11), (12, 24)]
    assert window_bounds(25, per_window=11, cut_after=[5]) == [(0, 5), (6, 15), (16, 24)]
    assert window_bounds(3, per_window=11, cut_after=[2, 7]) == [(0, 2)]
    spans = window_bounds(100, per_window=11, cut_after=[17, 40])
    assert spans[0][0] == 0 and spans[-1][1] == 99
    assert all(b + 1 == a for (_, b), (a, _) in zip(spans[:-1], spans[1:], strict=True))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 1e4), st.floats(0, 1e4), st.floats(0.5, 1e3), st.floats(0.5, 1e3)),
                min_size=1, max_size=6))
def test_boxes_parse_back_from_their_text(boxes):
    text = ";".join(f"{x!r},{y!r},{x + w!r},{y + h!r}" for x, y, w, h in boxes)
    parsed = parse_boxes(text)
    assert len(parsed) == len(boxes)
    for (x, y, w, h), p in zip(boxes, parsed, strict=True):
        assert p == pytest.approx((x, y, x + w, y + h))


@pytest.mark.parametrize("text", ["", "1,2,3", "1,2,3,4,5", "a,b,c,d", "10,10,5,20", "1,2,3,nan", ";;"])
def test_bad_boxes_are_one_clear_error(text):
    with pytest.raises(ConfigError, match=r"\(crowns\)") as err:
        parse_boxes(text)
    assert err.value.settings == ("crowns",)


def test_given_crowns_from_boxes_json_and_detections(tmp_path):
    m = given_crowns("10,20,110,200; 300,0,640,300", frame_wh=(640, 360), cfg=CFG, nms_iou=0.5, conf_threshold=0.35)
    assert [c.xyxy for c in m.crowns] == [(10, 20, 110, 200), (300, 0, 640, 300)]
    assert all(c.confidence == 1.0 and c.source == "given" for c in m.crowns) and m.still
    with pytest.raises(ConfigError, match=r"outside the 640×360 frame \(crowns\)"):
        given_crowns("700,10,800,90", frame_wh=(640, 360), cfg=CFG, nms_iou=0.5, conf_threshold=0.35)
    doc = tmp_path / "crowns.json"
    doc.write_text(json.dumps({"crowns": [c.to_dict() for c in m.crowns]}))
    again = given_crowns(doc, frame_wh=(640, 360), cfg=CFG, nms_iou=0.5, conf_threshold=0.35)
    assert [c.xyxy for c in again.crowns] == [c.xyxy for c in m.crowns]
    # the MOT detections of `windcam detector run --every 3`: frames 1, 4, 7, …
    rng = np.random.default_rng(7)
    rows = []
    for f in range(1, 90, 3):
        for x1, y1, x2, y2 in TRUTH[:2]:
            j = rng.normal(0, 2, 4)
            rows.append(f"{f},-1,{x1 + j[0]:.2f},{y1 + j[1]:.2f},{x2 - x1:.2f},{y2 - y1:.2f},0.5,-1,-1,-1")
    mot = tmp_path / "detections.txt"
    mot.write_text("\n".join(rows) + "\n")
    voted = given_crowns(mot, frame_wh=(640, 360), cfg=CFG, nms_iou=0.5, conf_threshold=0.35)
    assert len(voted) == 2 and voted.surveyed == 30 and all(c.share == 1.0 for c in voted.crowns)
    bad = tmp_path / "bad.json"
    bad.write_text('{"nothing": 1}')
    with pytest.raises(ConfigError, match=r"crowns\.json"):
        given_crowns(bad, frame_wh=(640, 360), cfg=CFG, nms_iou=0.5, conf_threshold=0.35)
    with pytest.raises(ConfigError, match="does not exist"):
        given_crowns(tmp_path / "missing.json", frame_wh=(640, 360), cfg=CFG, nms_iou=0.5, conf_threshold=0.35)


def test_a_crown_filling_the_frame_at_low_confidence_is_read():
    """A webcam on one tree: the detector's whole-frame box at 0.25–0.35 in every frame
    (under the seed's 0.35 in most) is one crown above c_min 0.4."""
    rng = np.random.default_rng(9)
    dets = [Detections([[rng.uniform(0, 4), 0, 160 - rng.uniform(0, 4), 120]], [rng.uniform(0.25, 0.35)])
            for _ in range(40)]
    m = crown_map(dets, frame_wh=(160, 120), cfg=CFG, nms_iou=0.5, conf_threshold=0.35)
    assert len(m) == 1 and m.crowns[0].confidence > 0.4
    assert m.crowns[0].xyxy[0] < 4 and m.crowns[0].xyxy[2] > 156


def test_a_crown_covered_by_a_passer_by_is_left_out_of_that_segment():
    """The map's crowns hold still through a passer-by, where SORT's track would break: the
    crown whose window a dark block crosses is read but not fused; the other one is. Alone,
    it leaves the segment without an estimate, and the reason says why."""
    from windcam.clips import ClipSpec
    from windcam.estimate.config import EstimateConfig
    from windcam.estimate.run import estimate_tracks
    from windcam.estimate.segments import Segment
    from windcam.train.data import Norm

    rng = np.random.default_rng(4)
    base = rng.integers(90, 140, (120, 240)).astype(np.uint8)
    grey = []
    for k in range(20):
        g = base.copy()
        if 8 <= k < 12:  # a passer-by walking through the left crown's window
            x = 10 + 10 * (k - 8)
            g[:, x : x + 80] = 15
        grey.append(g)
    seg = Segment(0, 0.0, np.arange(20) * 0.135, [np.dstack([g] * 3) for g in grey], grey)
    crowns = CrownMap(
        (Crown(1, (10.0, 10.0, 110.0, 110.0), 0.9), Crown(2, (140.0, 10.0, 230.0, 110.0), 0.9)), (240, 120)
    )
    spec = ClipSpec(out_size=32)
    model = lambda x: np.full(len(x), 10.0, np.float32)  # noqa: E731
    cfg = EstimateConfig()
    est = estimate_tracks(
        seg,
        crowns.tracks(20),
        model,
        spec=spec,
        norm=Norm(0.5, 0.2),
        cfg=cfg,
        camera="fixed",
        max_occlusion=cfg.crowns.occlusion_frac,
    )
    by_id = {t.track_id: t for t in est.trees}
    assert by_id[1].occluded and not by_id[1].used
    assert by_id[1].occluder_share > 0.3 and by_id[2].occluder_share < 0.01
    assert not by_id[2].occluded and by_id[2].used and est.fused.n_trees == 1
    off = estimate_tracks(seg, crowns.tracks(20), model, spec=spec, norm=Norm(0.5, 0.2), cfg=cfg, camera="fixed")
    assert off.fused.n_trees == 2  # the default (SORT's route) reads every tree
    alone = CrownMap(crowns.crowns[:1], (240, 120))  # a passer-by in front of the only crown: no reading
    one = estimate_tracks(seg, alone.tracks(20), model, spec=spec, norm=Norm(0.5, 0.2), cfg=cfg, camera="fixed",
                          max_occlusion=cfg.crowns.occlusion_frac)
    assert one.fused.n_trees == 0 and "occluded (a passer-by covering more than 5% of its window)" in one.reason


def test_a_model_output_below_zero_reads_as_calm_and_is_counted():
    """A wind speed is never negative: a model extrapolating below its calmest clips reads 0."""
    from windcam.clips import ClipSpec
    from windcam.estimate.config import EstimateConfig
    from windcam.estimate.run import estimate_tracks
    from windcam.estimate.segments import Segment
    from windcam.train.data import Norm

    grey = [np.random.default_rng(k).integers(90, 140, (120, 240)).astype(np.uint8) for k in range(20)]
    seg = Segment(0, 0.0, np.arange(20) * 0.135, [np.dstack([g] * 3) for g in grey], grey)
    crowns = CrownMap(
        (Crown(1, (10.0, 10.0, 110.0, 110.0), 0.9), Crown(2, (140.0, 10.0, 230.0, 110.0), 0.9)), (240, 120)
    )
    model = lambda x: np.array([-14.2, 6.0], np.float32)[: len(x)]  # noqa: E731
    est = estimate_tracks(seg, crowns.tracks(20), model, spec=ClipSpec(out_size=32), norm=Norm(0.5, 0.2),
                          cfg=EstimateConfig(), camera="fixed")
    assert [(t.wind_kmh, t.clipped) for t in est.trees] == [(0.0, True), (6.0, False)]
    assert est.fused.wind_kmh == pytest.approx(3.0)


def test_a_given_box_must_lie_inside_the_frame_and_be_large_enough_to_read():
    """A clipped box or a box of a few pixels was read as a storm (issue #44): now refused."""
    from windcam.errors import ConfigError

    def given(text: str, min_px: float = 16.0) -> CrownMap:
        return given_crowns(text, frame_wh=(320, 240), cfg=CFG, nms_iou=0.5, conf_threshold=0.35, min_crown_px=min_px)

    assert given("0,0,320,240").crowns[0].xyxy == (0.0, 0.0, 320.0, 240.0)  # the whole frame is inside
    assert len(given("10,10,26,26")) == 1  # exactly the floor
    for text, what in (("250,200,400,300", "reaches outside the 320×240 frame"),
                       ("-50,-50,100,100", "reaches outside the 320×240 frame"),
                       ("0,0,2,2", "is 2×2 px; the motion reader needs a crown at least 16 px"),
                       ("10,10,25,200", "is 15×190 px"),
                       ("400,10,500,90", "lies outside the 320×240 frame")):
        with pytest.raises(ConfigError, match=what):
            given(text)
    assert len(given("0,0,2,2", min_px=0)) == 1  # the floor is a setting


def test_check_crowns_finds_what_needs_no_frame(tmp_path):
    from windcam.errors import ConfigError
    from windcam.estimate.crowns import check_crowns

    check_crowns("10,10,60,60")
    for spec, what in (("abc", "is not a box"), (str(tmp_path / "none.json"), "does not exist")):
        with pytest.raises(ConfigError, match=what):
            check_crowns(spec)
    bad = tmp_path / "bad.txt"
    bad.write_text("frame x y\n")
    with pytest.raises(ConfigError, match="expected MOT rows"):
        check_crowns(bad)


def test_a_detected_crown_too_small_to_read_is_left_out_with_its_reason():
    """Crowns below min_crown_px are read (trees.csv keeps them, marked small) but not fused;
    a segment whose every crown is small, or whose crowns fail for different causes, says so
    cause by cause."""
    from windcam.clips import ClipSpec
    from windcam.estimate.config import EstimateConfig
    from windcam.estimate.run import estimate_tracks
    from windcam.estimate.segments import Segment
    from windcam.train.data import Norm

    grey = [np.random.default_rng(k).integers(90, 140, (120, 240)).astype(np.uint8) for k in range(20)]
    seg = Segment(0, 0.0, np.arange(20) * 0.135, [np.dstack([g] * 3) for g in grey], grey)
    model = lambda x: np.full(len(x), 47.0, np.float32)  # noqa: E731  (what a 2 px box read)
    cfg = EstimateConfig()

    def read(*crowns: Crown):
        return estimate_tracks(seg, CrownMap(crowns, (240, 120)).tracks(20), model, spec=ClipSpec(out_size=32),
                               norm=Norm(0.5, 0.2), cfg=cfg, camera="fixed")

    tiny, big, faint = (Crown(1, (10.0, 10.0, 20.0, 22.0), 0.9), Crown(2, (140.0, 10.0, 230.0, 110.0), 0.9),
                        Crown(3, (30.0, 30.0, 120.0, 110.0), 0.2))
    both = read(tiny, big)
    assert [(t.small, t.used) for t in both.trees] == [(True, False), (False, True)] and both.fused.n_trees == 1
    alone = read(tiny)
    assert alone.fused.n_trees == 0
    assert alone.reason == "every tree smaller than the 16 px the reader needs (min_crown_px)"
    mixed = read(tiny, faint)
    assert mixed.reason == ("no tree to fuse: 1 smaller than the 16 px the reader needs (min_crown_px), "
                            "1 below c_min 0.4")
    assert read(faint).reason == "every tree below c_min 0.4"
