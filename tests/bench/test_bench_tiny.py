"""``windcam bench --size tiny`` end to end: every stage runs and every table is filled
(not the accuracy: tiny models learn nothing); a rerun skips every stage; one changed value
reruns only the stages downstream of it; report.html renders in headless Chromium."""

import json
import re

import pytest

from tests.browser import chromium_dom, chromium_screenshot, console_errors
from windcam.bench.stages import STAGES

TITLES = ["Table 4.5", "Table 5.1", "Table 5.2", "Table A.3", "Detector", "Table 5.3", "Table 5.4", "Table 5.5",
          "c_min sweep", "Simulator floor", "Departures"]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    from windcam.cli import main

    out = tmp_path_factory.mktemp("bench") / "run"
    assert main(["bench", "--size", "tiny", "--out", str(out)]) == 0
    return out


def _records(out):
    return {p.stem: json.loads(p.read_text()) for p in (out / ".stages").glob("*.json")}


def test_every_stage_ran_and_every_table_is_filled(tiny_run):
    records = _records(tiny_run)
    assert set(records) == {s.name for s in STAGES}
    md = (tiny_run / "results.md").read_text()
    for title in TITLES:
        assert f"### {title}" in md, title
    tables = re.split(r"^### ", md, flags=re.M)[1:]
    for t in tables:
        rows = [ln for ln in t.splitlines() if ln.startswith("| ") and "---" not in ln][1:]
        assert rows, f"table without rows: {t.splitlines()[0]}"
        assert any(re.search(r"\d", r) for r in rows), f"table without numbers: {t.splitlines()[0]}"
    # the flow baseline is in every comparison table
    for name in ("Table 5.2", "Table A.3", "Table 5.3", "Table 5.4", "Table 5.5"):
        block = next(t for t in tables if t.startswith(name))
        assert "flow baseline" in block or "flow magnitude + isotonic" in block, name
    res = json.loads((tiny_run / "report" / "results.json").read_text())["phase2"]
    assert set(res) == {"fixed camera", "vehicle"}
    for camp in res.values():
        assert camp["segments"] > 0 and camp["c_min"] in (0.3, 0.5)
        assert {r["row"] for r in camp["ablation"] if r.get("n")} >= {"segment weighted, + flow",
                                                                     "per tree, flow baseline (isotonic)"}
    for name in ("floor_phase1.json", "floor_phase2-fixed.json", "phase2_scatter.png", "cmin_sweep.png"):
        assert (tiny_run / "report" / name).stat().st_size > 0
    assert (tiny_run / "phase2" / "frame.png").stat().st_size > 0


def test_rerun_skips_every_stage_and_a_change_reruns_only_downstream(tiny_run, tmp_path):
    from windcam.bench import load_bench_config, run_bench

    runs = run_bench(load_bench_config("tiny"), tiny_run, size="tiny")
    assert {r.status for r in runs} == {"cached"}
    config = tmp_path / "bench.yaml"
    config.write_text("phase2:\n  c_min_sweep: [0.35, 0.5]\n")
    runs = run_bench(load_bench_config("tiny", config), tiny_run, size="tiny")
    assert [r.name for r in runs if r.status == "ran"] == ["report"]
    config.write_text("phase2:\n  c_min_sweep: [0.35, 0.5]\ntrain:\n  max_epochs_motion: 1\n")
    runs = run_bench(load_bench_config("tiny", config), tiny_run, size="tiny")
    assert [r.name for r in runs if r.status == "ran"] == ["train-motion", "train-motion-grey",
                                                          "train-motion-seed", "phase2", "report"]
    res = json.loads((tiny_run / "report" / "results.json").read_text())["phase2"]
    assert [s["c_min"] for s in res["fixed camera"]["test_sweep"]] == [0.35, 0.5]


def test_report_renders_in_chromium(tiny_run, tmp_path):
    import cv2

    dom, log = chromium_dom(tiny_run / "report.html", tmp_path)
    m = re.search(r'data-check="images=(\d+) broken=(\d+)"', dom)
    assert m is not None, log[-2000:]
    assert int(m[1]) >= 8 and int(m[2]) == 0
    assert console_errors(log) == []
    assert "Table 5.4" in dom
    shot = cv2.imread(str(chromium_screenshot(tiny_run / "report.html", tmp_path)), cv2.IMREAD_GRAYSCALE)
    assert shot is not None
    shot = shot.astype(float)
    assert shot.std() > 10  # text and figures drawn, not a blank page
    assert (shot < 128).mean() > 0.01
