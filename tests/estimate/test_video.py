"""The estimate end to end on a small simulated multi-tree video, with a tiny motion model
and the shipped detector on ONNX Runtime (the shipped motion models are tested elsewhere;
the training-free detector loses crowns of simulated phase2 scenes in some frames, which
issue #11 records, so it would make this test about the detector)."""

import json

import av
import numpy as np
import pandas as pd
import pytest

from windcam.estimate.config import EstimateConfig
from windcam.estimate.video import estimate_video


def test_estimate_writes_every_output(tiny_motion_model, phase2_video, tmp_path):
    result = estimate_video(phase2_video, tmp_path / "e", model=tiny_motion_model, detector="default",
                            detector_backend="onnx", backend="torch", cfg=EstimateConfig(c_min=0.0))
    seg = pd.read_csv(tmp_path / "e" / "segments.csv")
    assert list(seg.columns) == ["t_start_utc", "t_end_utc", "wind_kmh", "lo_kmh", "hi_kmh", "n_trees", "reason"]
    assert len(seg) == 2  # 6 s holds two disjoint 2.7 s segments
    start = pd.Timestamp(seg["t_start_utc"][0])
    assert (pd.Timestamp(seg["t_end_utc"][0]) - start).total_seconds() == pytest.approx(2.7, abs=1e-3)
    assert (seg["n_trees"] >= 1).all() and np.isfinite(seg["wind_kmh"]).all()
    trees = pd.read_csv(tmp_path / "e" / "trees.csv")
    assert set(trees["segment"]) == {0, 1} and (trees["frames_seen"] >= 15).all()
    assert (trees.groupby("segment").size().to_numpy() == seg["n_trees"].to_numpy()).all()
    meta = json.loads((tmp_path / "e" / "segments.json").read_text())
    assert len(meta["segments"]) == 2 and meta["segments"][0]["trees"]
    assert meta["moving_share"] == 0.0 and "Moving camera" not in (tmp_path / "e" / "report.html").read_text()
    with av.open(str(tmp_path / "e" / "annotated.mp4")) as c:
        assert sum(1 for _ in c.decode(video=0)) == 40  # the 20 sampled frames of each segment
    assert len(result.segments) == 2


def test_trees_seen_from_a_moving_camera_are_flagged(tiny_motion_model, phase2_video, tmp_path, caplog):
    """The shipped model misreads moving-camera trees (docs/results.md): with it, the log,
    segments.json and the report say how many of the trees read were seen so; a model of
    one's own gets the share but no warning."""
    cfg = EstimateConfig(c_min=0.0, camera="moving")
    estimate_video(phase2_video, tmp_path / "m", model="default", detector="default", detector_backend="onnx",
                   annotate=False, cfg=cfg)
    meta = json.loads((tmp_path / "m" / "segments.json").read_text())
    assert meta["moving_share"] == 1.0 and meta["shipped_model"]
    assert "Moving camera:</b> 100%" in (tmp_path / "m" / "report.html").read_text()
    assert any("moving camera" in r.getMessage() for r in caplog.records if r.levelname == "WARNING")
    caplog.clear()
    estimate_video(phase2_video, tmp_path / "own", model=tiny_motion_model, detector="default",
                   detector_backend="onnx", backend="torch", annotate=False, cfg=cfg)
    meta = json.loads((tmp_path / "own" / "segments.json").read_text())
    assert meta["moving_share"] == 1.0 and not meta["shipped_model"]
    assert "Moving camera" not in (tmp_path / "own" / "report.html").read_text()
    assert not any("moving camera" in r.getMessage() for r in caplog.records)
    estimate_video(phase2_video, tmp_path / "twin", model="default", moving_model=tiny_motion_model,
                   detector="default", detector_backend="onnx", backend="torch", annotate=False, cfg=cfg)
    meta = json.loads((tmp_path / "twin" / "segments.json").read_text())  # a moving-camera model of one's own
    assert meta["shipped_model"] and meta["moving_model"] == str(tiny_motion_model)
    assert "Moving camera" not in (tmp_path / "twin" / "report.html").read_text()
    assert not any("moving camera" in r.getMessage() for r in caplog.records)


def test_segments_without_trees_say_why(tiny_motion_model, tmp_path):
    from windcam.video.writer import VideoWriter

    path = tmp_path / "20240601T120000Z_sky.mp4"
    sky = np.linspace([120, 150, 200], [170, 200, 240], 96)[:, None, :].repeat(160, axis=1)
    rng = np.random.default_rng(63)
    with VideoWriter(path, width=160, height=96, fps=10) as w:
        for _ in range(30):  # a camera's own noise: the frames differ (not a frozen view)
            w.write((sky + rng.normal(0, 4, sky.shape)).clip(0, 255).astype(np.uint8))
    estimate_video(path, tmp_path / "e", model=tiny_motion_model, detector="vegetation", backend="torch")
    seg = pd.read_csv(tmp_path / "e" / "segments.csv")
    assert seg["reason"][0].startswith("no tree detected; try --crowns") and np.isnan(seg["wind_kmh"][0])
    estimate_video(path, tmp_path / "f", model=tiny_motion_model, detector="vegetation", backend="torch",
                   cfg=EstimateConfig(camera="fixed"))
    seg = pd.read_csv(tmp_path / "f" / "segments.csv")
    assert seg["reason"].tolist() == ["no crown found in 50% of the frames of its 30 s window; try --crowns "
                                      "x1,y1,x2,y2 or the other --detector (default / vegetation)"]


@pytest.mark.parametrize(("bgr", "why"), [((4, 4, 4), "view too dark to read"),
                                          ((128, 128, 128), "view without contrast")])
def test_a_dark_or_blank_view_gives_a_reason_not_a_number(tiny_motion_model, tmp_path, bgr, why):
    """Night, a covered lens, a blank frame: no crown is read (even given ones), the reason says why."""
    from windcam.video.writer import VideoWriter

    path = tmp_path / "20240601T120000Z_dark.mp4"
    with VideoWriter(path, width=160, height=96, fps=10) as w:
        for _ in range(30):
            w.write(np.full((96, 160, 3), bgr, np.uint8))
    estimate_video(path, tmp_path / "e", model=tiny_motion_model, detector="vegetation", backend="torch",
                   crowns="10,10,150,90")
    seg = pd.read_csv(tmp_path / "e" / "segments.csv")
    assert seg["reason"][0].startswith(why) and np.isnan(seg["wind_kmh"][0]) and seg["n_trees"][0] == 0


def test_too_short_or_corrupt_video_is_one_clear_error(tiny_motion_model, tmp_path):
    from windcam.errors import VideoError
    from windcam.video.writer import VideoWriter

    short = tmp_path / "20240601T120000Z_short.mp4"
    with VideoWriter(short, width=64, height=64, fps=10) as w:
        for _ in range(12):
            w.write(np.zeros((64, 64, 3), np.uint8))
    with pytest.raises(VideoError, match=r"shorter than one 2\.7 s segment"):
        estimate_video(short, tmp_path / "s", model=tiny_motion_model, detector="vegetation", backend="torch")
    bad = tmp_path / "20240601T120000Z_bad.mp4"
    bad.write_bytes(b"\x00\x00\x00\x18ftypmp42" + bytes(200))
    with pytest.raises(VideoError):
        estimate_video(bad, tmp_path / "b", model=tiny_motion_model, detector="vegetation", backend="torch")


def test_several_videos_on_dask_workers_match_one_process(tiny_motion_model, phase2_video, tmp_path):
    import shutil

    from windcam.estimate.video import estimate_videos

    videos = [phase2_video, tmp_path / f"{phase2_video.stem}_copy.mp4"]
    shutil.copy(phase2_video, videos[1])
    kw = {"model": tiny_motion_model, "detector": "vegetation", "backend": "torch", "annotate": False}
    local = estimate_videos(videos, tmp_path / "local", **kw)
    spread = estimate_videos(videos, tmp_path / "dask", workers=2, **kw)
    assert [r.out.name for r in spread] == [v.stem for v in videos]
    for a, b in zip(local, spread, strict=True):
        pd.testing.assert_frame_equal(a.segments, b.segments)
        assert (b.out / "segments.csv").read_text() == (a.out / "segments.csv").read_text()


def test_videos_with_the_same_name_are_refused(tiny_motion_model, phase2_video, tmp_path):
    import shutil

    from windcam.errors import VideoError
    from windcam.estimate.video import estimate_videos

    (tmp_path / "b").mkdir()
    other = shutil.copy(phase2_video, tmp_path / "b" / phase2_video.name)
    with pytest.raises(VideoError, match="share a file name"):
        estimate_videos([phase2_video, other], tmp_path / "o", model=tiny_motion_model, detector="vegetation")


def test_moving_camera_trees_are_read_by_the_moving_model(tiny_motion_model, phase2_video, tmp_path):
    """With a moving-camera model, the trees whose window follows a moving camera are read
    by it (as if it were the only model) and the fixed-camera trees by the main model."""
    def winds(name, **kw):
        estimate_video(phase2_video, tmp_path / name, detector="default", detector_backend="onnx", backend="torch",
                       annotate=False, **kw)
        return pd.read_csv(tmp_path / name / "trees.csv")["wind_kmh"].to_numpy()

    moving = EstimateConfig(c_min=0.0, camera="moving")
    fixed = EstimateConfig(c_min=0.0, camera="fixed")
    both = winds("both", model=tiny_motion_model, moving_model="default-cnn", cfg=moving)
    np.testing.assert_allclose(both, winds("alone", model="default-cnn", moving_model=None, cfg=moving), atol=2e-3)
    assert not np.allclose(both, winds("main", model=tiny_motion_model, moving_model=None, cfg=moving), atol=0.1)
    np.testing.assert_allclose(winds("fixed", model=tiny_motion_model, moving_model="default-cnn", cfg=fixed),
                               winds("fixed_alone", model=tiny_motion_model, moving_model=None, cfg=fixed), atol=2e-3)
    meta = json.loads((tmp_path / "both" / "segments.json").read_text())
    assert meta["moving_model"].endswith("motion-cnn.safetensors")


def test_a_moving_camera_model_must_cut_the_same_segments():
    from pathlib import Path

    from windcam.clips.spec import ClipSpec
    from windcam.errors import CheckpointError
    from windcam.estimate.run import MotionModel

    main = MotionModel(None, None, ClipSpec(), Path("main.onnx"))
    main.check_twin(MotionModel(None, None, ClipSpec(out_size=112, crop_margin=0.2), Path("twin.onnx")))
    with pytest.raises(CheckpointError, match=r"twin\.onnx samples 16 frames over 2\.7 s"):
        main.check_twin(MotionModel(None, None, ClipSpec(n_frames=16), Path("twin.onnx")))


def test_a_still_camera_reads_its_crown_map_in_every_segment(tiny_motion_model, phase2_video, tmp_path):
    """camera auto on a tripod scene: one crown map for the video (crowns.json), the same
    crowns in the same windows in every segment, the map drawn in the report."""
    out = tmp_path / "e"
    estimate_video(phase2_video, out, model=tiny_motion_model, detector="default", detector_backend="onnx",
                   backend="torch", annotate=False, cfg=EstimateConfig(c_min=0.0))
    doc = json.loads((out / "crowns.json").read_text())
    assert doc["route"] == "map" and len(doc["windows"]) == 1 and doc["windows"][0]["still"]
    ids = {c["crown_id"] for c in doc["crowns"]}
    assert len(ids) >= 3 and all(0 < c["confidence"] <= 1 and c["share"] >= 0.5 for c in doc["crowns"])
    trees = pd.read_csv(out / "trees.csv")
    for _, g in trees.groupby("segment"):
        assert set(g["track_id"]) == ids and (g["frames_seen"] == 20).all() and (g["camera"] == "fixed").all()
    windows = trees.groupby("track_id")[["x1", "y1", "x2", "y2"]].nunique()
    assert (windows == 1).all().all()  # one window per crown for the whole video
    html = (out / "report.html").read_text()
    assert "crown map gathered over the video" in html and (out / "crowns.png").stat().st_size > 0


def test_given_crowns_are_read_in_every_segment_with_confidence_one(tiny_motion_model, phase2_video, tmp_path):
    from windcam.cli import main

    out = tmp_path / "g"
    assert main(["estimate", str(phase2_video), "--model", str(tiny_motion_model), "--model-backend", "torch",
                 "--crowns", "10,20,110,200;300,40,420,250", "--no-video", "--out", str(out)]) == 0
    trees = pd.read_csv(out / "trees.csv")
    assert trees.groupby("segment").size().tolist() == [2, 2] and (trees["confidence"] == 1.0).all()
    first = trees[trees["track_id"] == 1].iloc[0]
    assert first["x1"] < 10 and first["x2"] > 110  # the box padded by the model's crop margin
    assert json.loads((out / "crowns.json").read_text())["route"] == "given"
    again = tmp_path / "again"  # the crowns.json of a run, given back
    assert main(["estimate", str(phase2_video), "--model", str(tiny_motion_model), "--model-backend", "torch",
                 "--crowns", str(out / "crowns.json"), "--no-video", "--out", str(again)]) == 0
    pd.testing.assert_frame_equal(pd.read_csv(again / "trees.csv"), trees)


def test_sort_on_the_surveys_floor_detections_sees_what_the_threshold_detector_sees(phase2_video):
    """A window read by SORT reuses the survey's detections (down to the floor), cut at the
    threshold: the same boxes the detector gives at that threshold."""
    from windcam.detect import DetectConfig, open_detector
    from windcam.estimate.run import open_motion_model
    from windcam.estimate.segments import iter_segments, segment_spec

    spec = open_motion_model("default", threads=1).spec
    seg = next(iter_segments(phase2_video, segment_spec(spec)))
    floor = open_detector("default", backend="onnx", cfg=DetectConfig(conf_threshold=0.05)).detect(seg.bgr[:6])
    at = open_detector("default", backend="onnx", cfg=DetectConfig()).detect(seg.bgr[:6])
    for f, a in zip(floor, at, strict=True):
        cut = f[f.confidence >= 0.35]
        assert len(cut) == len(a) and len(f) > len(a)
        np.testing.assert_allclose(cut.xyxy, a.xyxy, atol=1e-3)


def test_a_site_calibration_from_an_earlier_run_is_applied_per_tree(tiny_motion_model, phase2_video, tmp_path):
    """calibrate on a run's readings and its station, then estimate with the calibration: the
    trees read through the map (monotone, so their order holds) and the report says so."""
    from typer.testing import CliRunner

    from windcam.calibrate import load_calibration
    from windcam.cli import app

    kw = dict(model=tiny_motion_model, detector="default", detector_backend="onnx", backend="torch",
              cfg=EstimateConfig(c_min=0.0), annotate=False)
    raw = estimate_video(phase2_video, tmp_path / "raw", **kw)
    station = sorted((phase2_video.parent.parent / "station").glob("en_climate_hourly_*.csv"))
    cal_path = tmp_path / "cal.json"
    done = CliRunner().invoke(app, ["calibrate", str(tmp_path / "raw"), "--out", str(cal_path),
                                    *[a for p in station for a in ("--station", str(p))]])
    assert done.exit_code == 0, done.output
    assert "no held-out day" in done.output  # one recording day: all of it fits
    cal = load_calibration(cal_path)
    calibrated = estimate_video(phase2_video, tmp_path / "cal", calibration=cal_path, **kw)
    before, after = raw.trees["wind_kmh"].to_numpy(), calibrated.trees["wind_kmh"].to_numpy()
    assert np.allclose(after, cal(before), atol=2e-3)
    assert cal.station_kmh.min() - 1e-3 <= after.min() and after.max() <= cal.station_kmh.max() + 1e-3
    meta = json.loads((tmp_path / "cal" / "segments.json").read_text())
    assert meta["calibration"]["fit_days"] == 1 and meta["model_id"] == cal.model_id
    assert "Site calibration applied" in (tmp_path / "cal" / "report.html").read_text()
    again = CliRunner().invoke(app, ["calibrate", str(tmp_path / "cal"), "--out", str(tmp_path / "c2.json"),
                                     "--station", str(station[0])])
    assert again.exit_code == 1 and "was estimated with a calibration" in str(again.exception)


def test_segment_times_count_from_the_first_frame_whatever_the_streams_clock(tiny_motion_model, tmp_path):
    """A stream whose clock starts at 2 s (MPEG-TS, a camera's MP4): the name's UTC time is
    the first frame's, so segment 0 starts at it, not 2 s later."""
    from fractions import Fraction

    path = tmp_path / "20240601T120000Z.mp4"
    rng = np.random.default_rng(0)
    with av.open(str(path), "w") as out:
        s = out.add_stream("libx264", rate=15)
        s.width, s.height, s.pix_fmt = 160, 120, "yuv420p"
        s.codec_context.time_base = Fraction(1, 15)
        for i in range(15 * 6):
            frame = av.VideoFrame.from_ndarray(rng.integers(0, 255, (120, 160, 3), dtype=np.uint8), format="rgb24")
            frame.pts, frame.time_base = 30 + i, Fraction(1, 15)
            for packet in s.encode(frame):
                out.mux(packet)
        for packet in s.encode():
            out.mux(packet)
    result = estimate_video(path, tmp_path / "e", model=tiny_motion_model, detector="vegetation", backend="torch",
                            crowns="10,10,150,110", annotate=False)
    seg = result.segments
    assert seg["t_start_utc"].tolist()[:2] == ["2024-06-01T12:00:00Z", "2024-06-01T12:00:02.7Z"]
    assert seg["t_start_s"].tolist()[:2] == [0.0, 2.7]
    from windcam.predict.video import predict_video

    pred = predict_video(tiny_motion_model, path, tmp_path / "p", crop=(10, 10, 150, 110))
    first = pd.read_csv(tmp_path / "p" / "predictions.csv")["t_mid_utc"].iloc[0]
    assert pd.Timestamp(first) == pd.Timestamp("2024-06-01T12:00:01.35Z") and pred is not None


def test_a_feed_that_freezes_halfway_is_reported_frozen_from_then_on(tiny_motion_model, tmp_path):
    """4 s of a swaying texture, then its last frame for 7 s (a webcam that hung): the
    segments after the freeze are not read and say why; the summary counts them."""
    from windcam.features.quality import FROZEN
    from windcam.video.writer import VideoWriter

    rng = np.random.default_rng(44)
    base = rng.integers(40, 220, (96, 200, 3)).astype(np.uint8)
    path = tmp_path / "20240601T120000Z.mp4"
    with VideoWriter(path, width=160, height=96, fps=10) as w:
        frames = [base[:, 3 * (k % 4): 3 * (k % 4) + 160] for k in range(40)]
        for f in frames + [frames[-1]] * 70:
            w.write(np.ascontiguousarray(f))
    result = estimate_video(path, tmp_path / "e", model=tiny_motion_model, backend="torch", crowns="10,10,150,90",
                            annotate=False)
    seg = pd.read_csv(tmp_path / "e" / "segments.csv").fillna({"reason": ""})
    assert seg["reason"].tolist() == ["", "", FROZEN, FROZEN]
    assert seg["n_trees"].tolist() == [1, 1, 0, 0] and seg["wind_kmh"][2:].isna().all()
    assert (result.segments["reason"] == FROZEN).sum() == 2


def test_a_video_without_a_start_time_says_its_times_are_blank(tiny_motion_model, tree_video, tmp_path, caplog):
    """No time in the name, no --start-utc, no station: the winds are read, the UTC columns
    are blank, t_start_s places each segment, and the log and the report say so."""
    with caplog.at_level("WARNING", logger="windcam.estimate.video"):
        estimate_video(tree_video, tmp_path / "e", model=tiny_motion_model, backend="torch", annotate=False)
    seg = pd.read_csv(tmp_path / "e" / "segments.csv")
    assert seg["t_start_utc"].isna().all() and seg["t_start_s"].tolist() == [0.0]
    assert any("its UTC start is unknown" in r.getMessage() for r in caplog.records)
    report = (tmp_path / "e" / "report.html").read_text()
    assert "<b>No times:</b>" in report and "1 segment of 2.7 s" in report
