"""Site calibration: an isotonic map fitted on earlier estimate runs, scored on held-out
days, applied per tree before fusion."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from windcam.calibrate import Calibration, calibrate_runs, fit_calibration, load_calibration
from windcam.errors import CalibrationError


def test_the_map_is_monotone_and_holds_its_end_values_outside_the_fit():
    rng = np.random.default_rng(0)
    station = rng.uniform(0, 40, 500)
    reading = 1.8 * station + 6 + rng.normal(0, 3, station.size)  # a model reading high, as on a new site
    cal = fit_calibration(reading, station, model_id="m")
    x = np.linspace(-50, 300, 2000)
    y = cal(x)
    assert np.all(np.diff(y) >= 0)
    assert y[0] == cal.station_kmh[0] and y[-1] == cal.station_kmh[-1]  # flat beyond the fit, no extrapolation
    assert 0 <= cal(np.array([-1e6]))[0] <= 5 and 35 <= cal(np.array([1e6]))[0] <= 45
    assert np.abs(cal(reading) - station).mean() < 0.3 * np.abs(reading - station).mean()
    assert np.isnan(cal(np.array([np.nan]))[0])


@settings(max_examples=50, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 200), st.floats(0, 150)), min_size=2, max_size=60))
def test_any_fit_maps_sorted_readings_to_non_decreasing_winds(pairs):
    x, y = np.array(pairs).T
    if np.unique(x).size < 2:
        with pytest.raises(CalibrationError, match="at least two different values"):
            fit_calibration(x, y, model_id="m")
        return
    cal = fit_calibration(x, y, model_id="m")
    out = cal(np.sort(np.concatenate([x, np.linspace(-10, 250, 50)])))
    assert np.all(np.diff(out) >= -1e-9) and np.all(out >= 0) and np.all(out <= y.max() + 1e-9)


def test_a_calibration_file_round_trips_and_a_foreign_file_is_refused(tmp_path):
    cal = fit_calibration(np.array([1.0, 5, 9, 20]), np.array([2.0, 3, 8, 15]), model_id="abc", info={"n": 4})
    path = tmp_path / "cal.json"
    path.write_text(json.dumps(cal.to_dict()))
    back = load_calibration(path)
    assert back.model_id == "abc" and back.info["n"] == 4
    assert np.allclose(back(np.array([0.0, 7, 30])), cal(np.array([0.0, 7, 30])))
    (tmp_path / "other.json").write_text(json.dumps({"segments": []}))
    with pytest.raises(CalibrationError, match=r"other.json is not a calibration file"):
        load_calibration(tmp_path / "other.json")
    with pytest.raises(CalibrationError, match="does not exist"):
        load_calibration(tmp_path / "missing.json")


def _estimate_run(folder, days, *, model_id="abc", rng, gain=1.8, offset=6.0):
    """An estimate folder's segments.json: 3 trees per segment every 10 min, 6 h a day,
    reading ``gain`` × the station's wind + ``offset`` (+ noise); the station file beside it."""
    folder.mkdir(parents=True)
    segs, station = [], []
    for day in days:
        for k in range(36):
            t = pd.Timestamp(f"{day}T10:00:00Z") + pd.Timedelta(minutes=10 * k)
            wind = float(rng.uniform(2, 40))
            station.append((t, wind))
            trees = [{"track_id": j, "wind_kmh": gain * wind + offset + float(rng.normal(0, 2)),
                      "confidence": 0.8, "used": True, "camera": "fixed"} for j in range(3)]
            segs.append({"segment": len(segs), "t_start_utc": (t - pd.Timedelta(seconds=1.35)).isoformat(),
                         "trees": trees})
    (folder / "segments.json").write_text(json.dumps({"model": "default", "model_id": model_id, "fusion": "weighted",
                                                      "clip_s": 2.7, "moving_model": None, "segments": segs}))
    rows = "".join(f"{t.strftime('%Y-%m-%dT%H:%M:%SZ')},{w:.3f}\n" for t, w in station)
    path = folder / "station.csv"
    path.write_text("time_utc,wind_kmh\n" + rows)
    return path


def _days(start, n):
    return [str(d.date()) for d in pd.date_range(start, periods=n, freq="D")]


def test_calibrating_earlier_runs_lowers_the_error_on_held_out_days(tmp_path):
    rng = np.random.default_rng(3)
    a = _estimate_run(tmp_path / "a", _days("2025-03-01", 6), rng=rng)
    b = _estimate_run(tmp_path / "b", _days("2025-03-07", 6), rng=rng)
    result = calibrate_runs([tmp_path / "a", tmp_path / "b"], [str(a), str(b)], fit_days=4, n_boot=300)
    held = result.held_out
    assert result.calibration.info["fit_days"] == _days("2025-03-01", 4) and held["days"] == 8
    before, after = held["mae_before_kmh"]["value"], held["mae_after_kmh"]["value"]
    assert before > 15 and after < 0.15 * before
    assert held["mae_after_minus_before_kmh"]["ci95_high"] < 0  # the paired interval excludes zero


def test_bad_inputs_give_one_clear_error(tmp_path):
    rng = np.random.default_rng(4)
    station = _estimate_run(tmp_path / "a", _days("2025-03-01", 3), rng=rng)
    elsewhere = _estimate_run(tmp_path / "far", _days("2026-08-01", 3), rng=rng, model_id="other")
    with pytest.raises(CalibrationError, match="do not cover any segment"):
        calibrate_runs([tmp_path / "a"], [str(elsewhere)])
    with pytest.raises(CalibrationError, match="different motion models"):
        calibrate_runs([tmp_path / "a", tmp_path / "far"], [str(station), str(elsewhere)])
    with pytest.raises(CalibrationError, match="not a windcam estimate folder"):
        calibrate_runs([tmp_path], [str(station)])
    with pytest.raises(CalibrationError, match="fit_days 9: the runs hold 3 recording days"):
        calibrate_runs([tmp_path / "a"], [str(station)], fit_days=9)


def test_a_calibration_maps_each_tree_before_fusion_and_only_for_its_own_model():
    from windcam.clips import ClipSpec
    from windcam.estimate.config import EstimateConfig
    from windcam.estimate.crowns import Crown, CrownMap
    from windcam.estimate.run import MotionModel, estimate_tracks
    from windcam.estimate.segments import Segment
    from windcam.models.checkpoint import header_digest
    from windcam.train.data import Norm

    rng = np.random.default_rng(5)
    grey = [rng.integers(90, 140, (120, 240)).astype(np.uint8) for _ in range(20)]
    seg = Segment(0, 0.0, np.arange(20) * 0.135, [np.dstack([g] * 3) for g in grey], grey)
    crowns = CrownMap((Crown(1, (10.0, 10.0, 110.0, 110.0), 0.9), Crown(2, (140.0, 10.0, 230.0, 110.0), 0.6)),
                      (240, 120))
    cal = Calibration(np.array([0.0, 10.0, 40.0]), np.array([0.0, 4.0, 30.0]), "abc")
    model = lambda x: np.full(len(x), 10.0, np.float32)  # noqa: E731
    kw = dict(spec=ClipSpec(out_size=32), norm=Norm(0.5, 0.2), cfg=EstimateConfig(c_min=0.4), camera="fixed")
    est = estimate_tracks(seg, crowns.tracks(20), model, calibration=cal, **kw)
    assert [t.wind_kmh for t in est.trees] == [4.0, 4.0] and est.fused.wind_kmh == pytest.approx(4.0)

    from types import SimpleNamespace

    header = {"model": "motion-cnn", "norm": {}}
    mm = MotionModel(SimpleNamespace(header=header), Norm(0.5, 0.2), ClipSpec())
    assert mm.calibrated(Calibration(cal.reading_kmh, cal.station_kmh, header_digest(header)), "c.json")
    with pytest.raises(CalibrationError, match=r"c.json was fitted to the readings of another motion model"):
        mm.calibrated(cal, "c.json")


def test_the_report_says_a_calibration_was_applied():
    from windcam.estimate.report import _calibration_line

    assert "No site calibration" in _calibration_line({})
    line = _calibration_line({"calibration": {"path": "cal.json", "fit_days": 10, "first_day": "2025-03-01",
                                              "last_day": "2025-03-10"}})
    assert "Site calibration applied" in line and "10 earlier days" in line and "cal.json" in line
    assert "(isotonic)" in line
    scale = _calibration_line({"calibration": {"path": "cal.json", "fit_days": 10, "kind": "scale"}})
    assert "(a scale)" in scale


def test_a_scale_calibration_recovers_a_stations_gain_from_few_days_where_isotonic_overfits(tmp_path):
    """Ten station values (ten short days) of a station reading 1.4x what the model reads:
    the one-number map finds the gain; the isotonic map holds knots at those ten values."""
    rng = np.random.default_rng(7)
    truth_fit = np.repeat(rng.uniform(5, 40, 10), 20)  # 10 days x 20 segments, one station value a day
    reading_fit = truth_fit / 1.4 + rng.normal(0, 4, truth_fit.size)
    truth_test = rng.uniform(0, 45, 2000)
    reading_test = truth_test / 1.4 + rng.normal(0, 4, truth_test.size)
    scale = fit_calibration(reading_fit, truth_fit, model_id="m", kind="scale")
    iso = fit_calibration(reading_fit, truth_fit, model_id="m")
    assert scale.kind == "scale" and scale.reading_kmh.tolist() == [0.0, pytest.approx(reading_fit.max())]
    assert scale.station_kmh[1] / scale.reading_kmh[1] == pytest.approx(1.4, abs=0.08)
    mae = {name: np.abs(c(reading_test) - truth_test).mean() for name, c in (("scale", scale), ("iso", iso))}
    assert mae["scale"] < np.abs(reading_test - truth_test).mean() and mae["scale"] < mae["iso"]
    # held at the ends, not extrapolated
    assert scale(np.array([1e6]))[0] == scale.station_kmh[-1] and scale(np.array([-5.0]))[0] == 0.0
    path = tmp_path / "cal.json"
    path.write_text(json.dumps(scale.to_dict()))
    back = load_calibration(path)
    assert back.kind == "scale" and np.allclose(back(reading_test), scale(reading_test))
    doc = scale.to_dict() | {"kind": "spline"}
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    with pytest.raises(CalibrationError, match="kind 'spline'"):
        load_calibration(tmp_path / "bad.json")
    with pytest.raises(CalibrationError, match="does not rise"):
        fit_calibration(np.array([1.0, 2, 3]), np.array([0.0, 0, 0]), model_id="m", kind="scale")
    with pytest.raises(CalibrationError, match="expected one of isotonic, scale"):
        fit_calibration(reading_fit, truth_fit, model_id="m", kind="spline")


def test_the_cli_fits_a_scale_on_earlier_runs(tmp_path, capsys):
    from windcam.cli import main

    rng = np.random.default_rng(5)
    a = _estimate_run(tmp_path / "a", _days("2025-03-01", 6), rng=rng, gain=0.7, offset=0.0)
    assert main(["calibrate", str(tmp_path / "a"), "--station", str(a), "--out", str(tmp_path / "cal.json"),
                 "--fit-days", "3", "--kind", "scale"]) == 0
    out = capsys.readouterr().out
    assert "scale 1.4" in out and json.loads((tmp_path / "cal.json").read_text())["kind"] == "scale"
    assert main(["calibrate", str(tmp_path / "a"), "--station", str(a), "--out", str(tmp_path / "c2.json"),
                 "--kind", "cubic"]) != 0
    assert "--kind 'cubic'" in capsys.readouterr().err


def test_the_cli_says_when_a_calibration_does_not_help(tmp_path, capsys):
    """Fit days where the model reads half the station, held-out days where it reads it
    right: the map doubles readings it should leave alone, and the command says so."""
    from windcam.cli import main

    rng = np.random.default_rng(6)
    a = _estimate_run(tmp_path / "a", _days("2025-03-01", 3), rng=rng, gain=0.5, offset=0.0)
    b = _estimate_run(tmp_path / "b", _days("2025-03-04", 3), rng=rng, gain=1.0, offset=0.0)
    args = ["calibrate", str(tmp_path / "a"), str(tmp_path / "b"), "--station", str(a), str(b), "--fit-days", "3"]
    assert main([*args, "--out", str(tmp_path / "cal.json")]) == 0
    out = capsys.readouterr().out
    assert "does not lower the error" in out and "try --kind scale" in out
    assert main([*args, "--out", str(tmp_path / "scale.json"), "--kind", "scale"]) == 0
    out = capsys.readouterr().out
    assert "does not lower the error" in out and "try --kind scale" not in out
    good = _estimate_run(tmp_path / "c", _days("2025-03-01", 6), rng=rng, gain=0.5, offset=0.0)
    assert main(["calibrate", str(tmp_path / "c"), "--station", str(good), "--fit-days", "3",
                 "--out", str(tmp_path / "good.json")]) == 0
    assert "does not lower the error" not in capsys.readouterr().out
