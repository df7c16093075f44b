"""Every script under benchmarks/ runs at its smallest size, as a user runs it (a child
``python benchmarks/<script> ...`` from the repository root), and prints or writes at least
one real result: so a broken benchmark fails the fast suite instead of a later round.

Inputs a script needs (a simulated campaign, a YOLO export, a training dataset, a finished
phase-1 or site run) are made here at the smallest size by windcam's own commands, or are
the fixtures of tests/conftest.py (the vendored tree_window.mp4, the tiny datasets). Two
scripts have their smoke test elsewhere (:data:`COVERED_ELSEWHERE`); the guard test fails
for a new benchmark script that has neither.

Left out: the shell scripts (``benchmarks/rebuild.sh`` and the ``run*.sh`` /
``train_eval.sh`` recipes under detector/, motion/, phase1/ and site/): each renders and
trains for minutes to hours; the Python steps they call are smoke-tested here one by one.

Nothing here is marked slow: the module takes about 2.5 minutes on 2 cores (budget: 4).
"""

from __future__ import annotations

import hashlib
import json
import re
import socket
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
import pytest
import yaml

from tests.conftest import TREE_VIDEO, fixture_path

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "benchmarks"
#: Modules under benchmarks/ that are no scripts.
HELPERS = {"_util.py"}
#: Scripts whose smoke test lives in another test module (script → that module).
COVERED_ELSEWHERE = {
    "estimate/phase2.py": "tests/estimate/test_phase2_benchmark.py",
    "motion/crown_tracks.py": "tests/estimate/test_crown_tracks.py",
}


@dataclass
class Smoke:
    """One script's run: its child process, its tmp folder, the fixtures it asks for."""

    script: str
    tmp: Path
    request: pytest.FixtureRequest

    def run(self, *args: object, timeout: float = 120) -> str:
        """Run the script with ``args`` from the repository root; its stdout (exit 0 asserted)."""
        proc = subprocess.run(
            [sys.executable, str(BENCH / self.script), *map(str, args)],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )
        assert proc.returncode == 0, (
            f"{self.script} exited {proc.returncode}\n--- stdout\n{proc.stdout[-4000:]}\n"
            f"--- stderr\n{proc.stderr[-4000:]}"
        )
        return proc.stdout

    def fixture(self, name: str):
        return self.request.getfixturevalue(name)


CASES: dict[str, Callable[[Smoke], None]] = {}


def case(script: str) -> Callable[[Callable[[Smoke], None]], Callable[[Smoke], None]]:
    """Register the decorated function as the smoke test of ``benchmarks/<script>``."""

    def register(fn: Callable[[Smoke], None]) -> Callable[[Smoke], None]:
        assert script not in CASES, f"two smoke tests of {script}"
        CASES[script] = fn
        return fn

    return register


def table_rows(text: str) -> list[list[str]]:
    """The body rows (below the ``| --- |`` line) of every markdown table in ``text``, as cells."""
    rows, body = [], False
    for line in text.splitlines():
        if line.startswith("| ---"):
            body = True
        elif body and line.startswith("|"):
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
        else:
            body = False
    return rows


def _cli(*args: object) -> None:
    from windcam.cli import main

    assert main([str(a) for a in args]) == 0, args


# --------------------------------------------------------------------------- inputs
@pytest.fixture(scope="module")
def fixed_sim(tmp_path_factory) -> Path:
    """A fixed-camera phase2 campaign (benchmarks/estimate/crown_size_sim.yaml, shrunk: 3
    days of 3 s at 320x180, 10 fps, 4 trees; one segment each) with its YOLO export in
    ``<sim>.yolo``."""
    sim = tmp_path_factory.mktemp("fixed") / "sim"
    small = ["--days", 3, "--minutes", 0.05, "--size", "320x180", "--fps", 10, "--trees", 4]
    _cli("sim", "-c", BENCH / "estimate" / "crown_size_sim.yaml", *small, "--out", sim, "--export-yolo", f"{sim}.yolo")
    return sim


@pytest.fixture(scope="module")
def site_run(fixed_sim, tmp_path_factory) -> Path:
    """``benchmarks/site/run.sh``'s folders on the 3-day campaign (1 fit day, 2 test days):
    the shipped default on every day, ``windcam calibrate`` (isotonic and scale) on the fit
    day applied to the test days; the fine-tuned route is read by ``default-grey`` instead
    of a fine-tune (training one is run.sh's minutes)."""
    out = tmp_path_factory.mktemp("site") / "out"
    videos = sorted((fixed_sim / "videos").glob("*.mp4"))
    station = [a for f in sorted((fixed_sim / "station").glob("en_climate_hourly_*.csv")) for a in ("--station", f)]
    _cli("estimate", *videos, "--out", out / "shipped", "--no-video", *station)
    runs = sorted(p for p in (out / "shipped").iterdir() if p.is_dir())
    _cli("calibrate", *runs, "--out", out / "cal.json", "--fit-days", 1, *station)
    _cli("calibrate", *runs, "--out", out / "cal_scale.json", "--fit-days", 1, "--kind", "scale", *station)
    test = videos[1:]
    _cli("estimate", *test, "--out", out / "calibrated", "--no-video", "--calibration", out / "cal.json", *station)
    _cli("estimate", *test, "--out", out / "scaled", "--no-video", "--calibration", out / "cal_scale.json", *station)
    _cli("estimate", *test, "--out", out / "finetuned", "--no-video", "--model", "default-grey", *station)
    return out


@pytest.fixture(scope="module")
def phase1_run(tmp_path_factory) -> Path:
    """``benchmarks/phase1/run.sh OUT`` at the smallest size: its sim.yaml (8 days of 6 s at
    128x96), its dataset and train.yaml (1 epoch of 16 clips), evaluated on the test days
    with the floor. Seed 3: the test days' classes occur in training (a random baseline of
    0 would leave summarise.py's accuracy ÷ baseline undefined)."""
    out = tmp_path_factory.mktemp("phase1") / "out"
    here = BENCH / "phase1"
    small = ["--days", 8, "--minutes", 0.1, "--size", "128x96", "--fps", 10, "--seed", 3]
    _cli("sim", "-c", here / "sim.yaml", *small, "--out", out / "sim")
    dataset = {"videos": [f"{out}/sim/videos/*.mp4"], "station": [f"{out}/sim/station/en_climate_hourly_*.csv"]}
    (out / "dataset.yaml").write_text(yaml.safe_dump(dataset | {"clip": {"out_size": 32}}))  # as run.sh writes it
    _cli("dataset", "build", out / "dataset.yaml", "--out", out / "ds")
    scoring = ["--split", "test", "--sim", out / "sim", "--n-boot", 100]
    for task in ("classification", "regression"):
        text = (here / "train.yaml").read_text().replace("@DATASET@", str(out / "ds")).replace("@TASK@", task)
        cfg = yaml.safe_load(text) | {"max_epochs": 1, "epoch_clips": 16, "batch_size": 8}
        (out / f"train_{task}.yaml").write_text(yaml.safe_dump(cfg))
        _cli("train", out / f"train_{task}.yaml", "--out", out / "runs" / task)
        _cli("evaluate", out / "runs" / task / "best.safetensors", out / "ds", *scoring, "--out", out / "eval" / task)
    return out


# --------------------------------------------------------------------------- the cases
@case("bench_bench.py")
def _bench_bench(s: Smoke) -> None:
    from windcam.bench.stages import STAGES

    small = s.tmp / "small.yaml"  # the tiny preset shrunk further: 30 s instead of minutes
    small.write_text("""\
phase1: {days: 4, split: [2, 1, 1], minutes: 0.05, width: 128, height: 96}
train: {epoch_clips: 16, max_epochs_phase1: 1, max_epochs_motion: 1}
grid: {enabled: false}
detector: {epochs: 1, imgsz: 64, frame_every_s: 3.0}
phase2:
  sim: {days: 3, minutes: 0.05, width: 160, height: 96, fps: 10, n_trees: 2}
  split: [1, 1, 1]
  c_min_sweep: [0.3]
n_boot: 100
""")
    out = s.run("--config", small, timeout=240)
    assert re.search(r"tiny: [\d.]+ s end to end .* rerun with every stage cached", out), out
    assert {r[0] for r in table_rows(out)} == {st.name for st in STAGES}


@case("bench_build.py")
def _bench_build(s: Smoke) -> None:
    out = s.run("--days", 1, "--minutes", 0.05, "--repeat", 1, "--naive-clips", 1)
    res = json.loads(out.strip().splitlines()[-1])
    assert set(res) == {"decode_fps", "build_fps", "ratio", "naive_fps"} and all(v > 0 for v in res.values()), res


@case("bench_detect.py")
def _bench_detect(s: Smoke) -> None:
    out = s.run("--repeat", 1, "--size", "320x180")
    rows = table_rows(out)
    assert [r[0] for r in rows] == ["640x640", "384x640", "192x320 (default)"], out
    assert all(re.fullmatch(r"[\d.]+ ms", c) for r in rows for c in (r[1], r[2], r[3], r[5])), out


@case("bench_estimate.py")
def _bench_estimate(s: Smoke) -> None:
    out = s.run("--sizes", "320x180", "--seconds", 2.7)
    rows = table_rows(out)
    assert [r[1] for r in rows] == ["fixed, SORT (baseline)", "fixed, crown map", "vehicle 6 m/s, auto"], out
    assert all(r[0] == "320x180 30 fps" and r[4].endswith("x") for r in rows), out


@case("bench_flow.py")
def _bench_flow(s: Smoke) -> None:
    out = s.run("--repeat", 1)
    assert re.search(r"flow_magnitude, 20 frames, threads=2: +[\d.]+ ms/clip", out), out
    assert re.search(r"^2 threads: [\d.]+ ms/clip \(target <= 8 ms\)", out, re.M), out


@case("bench_sim.py")
def _bench_sim(s: Smoke) -> None:
    out = s.run("--seconds", 0.2, "--sizes", "320x180")
    rows = [ln.split() for ln in out.splitlines() if ln.startswith(("phase1 ", "phase2 "))]
    assert [(r[0], r[1]) for r in rows] == [("phase1", "320x180"), ("phase2", "320x180")], out
    assert all(float(r[3]) > 0 for r in rows)  # render + encode frames/s


@case("bench_train.py")
def _bench_train(s: Smoke) -> None:
    out = s.run("--size", 32, "--repeat", 1)
    for name in ("phase1-cnn", "motion-cnn"):
        assert re.search(rf"^{name}: training +[\d.]+ clips/s", out, re.M), out
        assert re.search(rf"^{name}: inference +[\d.]+ ms/clip PyTorch, +[\d.]+ ms/clip ONNX Runtime", out, re.M), out


@case("bench_weather.py")
def _bench_weather(s: Smoke) -> None:
    out = s.run("--repeat", 1)
    assert "files: 12 monthly V4 hourly CSVs, 8760 rows" in out, out
    assert re.search(r"ratio windcam/bare: [\d.]+ \(target <= 3.0\)", out), out


@case("detector/prepare.py")
def _detector_prepare(s: Smoke) -> None:
    export = s.fixture("fixed_sim").with_suffix(".yolo")
    out = s.tmp / "data"
    text = s.run(out, f"{export}:1", "--capture", 1)
    n = int(re.search(r"^(\d+) close-ups; dataset", text, re.M).group(1))
    assert (
        n
        == len(list((out / "images" / "closeup").glob("*.jpg")))
        == len(list((out / "labels" / "closeup").glob("*.txt")))
        >= 1
    )
    data = yaml.safe_load((out / "data.yaml").read_text())
    assert data["names"] == {0: "tree"} and str((out / "images" / "closeup").resolve()) in data["train"]
    assert len(list((out / "images" / export.name).glob("*.jpg"))) == len(
        list((export / "images" / "train").glob("*.jpg"))
    )  # --capture 1: every export frame copied (damaged)


@case("estimate/crown_map_vs_sort.py")
def _crown_map_vs_sort(s: Smoke) -> None:
    out = s.run(s.fixture("fixed_sim"))
    assert re.search(r"trees kept at c_min [\d.]+: seed's rule \d+, crown map \d+", out), out
    rows = table_rows(out)
    assert [r[0] for r in rows] == ["sort", "map"] and all(re.match(r"[\d.]+% of \d+", r[1]) for r in rows), out


@case("estimate/crown_size.py")
def _crown_size(s: Smoke) -> None:
    s.run(s.fixture("fixed_sim"), "--out", s.tmp / "cs", "--max-videos", 1, "--scales", "1,0.5")
    summary = json.loads((s.tmp / "cs" / "crown_size.json").read_text())
    assert summary["bins"] and summary["floor_px"] > 0 and summary["reference_px"] == 64.0
    rows = pd.read_csv(s.tmp / "cs" / "crowns.csv")
    assert set(rows["scale"]) == {1.0, 0.5} and rows["video"].nunique() == 1
    assert (s.tmp / "cs" / "crown_size.png").stat().st_size > 0


@case("estimate/reader.py")
def _reader(s: Smoke) -> None:
    out = s.run(s.fixture("fixed_sim"), "--out", s.tmp / "r")
    summary = json.loads((s.tmp / "r" / "reader.json").read_text())
    assert 0 < summary["matched_readings"] <= summary["readings"] and summary["per_tree"]["mae_kmh"] is not None
    assert summary["fused"]["floor_kmh"] is not None and "Per tree against the tree's own wind" in out
    rows = pd.read_csv(s.tmp / "r" / "reader_trees.csv")
    assert {"tree_kmh", "reader_kmh", "species", "height_px"} <= set(rows.columns)


@case("motion/gbm_reader.py")
def _gbm_reader(s: Smoke) -> None:
    sim = s.fixture("fixed_sim")
    s.run("features", sim, "--out", s.tmp / "f.csv", "--stills", 0.5, "--scales", "1,0.8")
    rows = pd.read_csv(s.tmp / "f.csv")
    assert rows["still"].any() and (rows.loc[rows["still"], "tree_kmh"] == 0).all() and rows["mag_p50"].notna().all()
    s.run("crowns", sim, "--out", s.tmp / "e.csv")  # the crowns as the estimate finds and cuts them
    found = pd.read_csv(s.tmp / "e.csv")
    assert len(found) and (found["route"] == "estimate").all() and found["log_aspect"].notna().all()
    s.run("fit", s.tmp / "f.csv", s.tmp / "e.csv", "--test", s.tmp / "f.csv", "--out", s.tmp / "fit",
          "--save", s.tmp / "r.safetensors", "--storm-weight", 0.5)
    report = json.loads((s.tmp / "fit" / "gbm_reader.json").read_text())
    assert report["clips"]["gbm"]["n"] == report["clips"]["cnn"]["n"] > 0
    assert (s.tmp / "r.safetensors").is_file() and "spearman" in report["expected_error"]


@case("motion/conditions.py")
def _conditions(s: Smoke) -> None:
    out = s.run(s.tmp / "cond", "--only", "clean", "--days", 1, "--train-dataset", s.fixture("tiny_flow_dataset"))
    res = json.loads((s.tmp / "cond" / "conditions.json").read_text())
    assert list(res) == ["clean"] and res["clean"]["_n"]["clips"] > 0
    for name in ("default-cnn", "default-grey", "flow baseline"):
        assert res["clean"][name]["mae_kmh"] >= 0, name
    assert [r[0].split(":")[0] for r in table_rows(out)] == ["clean"], out


@case("phase1/summarise.py")
def _phase1_summarise(s: Smoke) -> None:
    figures = s.tmp / "figures"  # never the default docs/img/results
    out = s.run(s.fixture("phase1_run"), "--figures", figures)
    for title in ("## Dataset", "## Classification (test,", "## Regression (test,"):
        assert title in out, title
    cells = {r[0]: r[1] for r in table_rows(out)}
    assert {"train", "val", "test", "accuracy", "mae_kmh", "label-noise floor MAE (same clips)"} <= set(cells), out
    assert sorted(p.name for p in figures.iterdir()) == [
        "phase1_classification_confusion.png",
        "phase1_classification_curves.png",
        "phase1_regression_curves.png",
        "phase1_regression_scatter.png",
    ]
    assert re.search(r"^regression: 1 epochs, best epoch 1", out, re.M), out


@case("provenance.py")
def _provenance(s: Smoke) -> None:
    """As committed (every asset) and after a rebuild (one asset, OUT/'s data digested),
    written into tmp folders: never over the committed records beside the assets."""
    s.run("--into", s.tmp / "all")
    assets = ROOT / "src" / "windcam" / "assets"
    records = sorted((s.tmp / "all").glob("*.provenance.json"))
    assert len(records) == len(list(assets.rglob("*.provenance.json"))) >= 8
    for rec in records:
        doc = json.loads(rec.read_text())
        path = assets / doc["file"]
        assert doc["sha256"] == hashlib.sha256(path.read_bytes()).hexdigest(), doc["file"]
        assert re.fullmatch(r"[0-9a-f]{40}", doc["git_commit"]) and doc["recipe"], doc
    data = s.tmp / "rebuild" / "dataset"
    data.mkdir(parents=True)
    (data / "clip.npy").write_bytes(b"clip")
    s.run("motion", s.tmp / "rebuild", "--into", s.tmp / "motion")
    docs = [json.loads(p.read_text()) for p in sorted((s.tmp / "motion").glob("*.json"))]
    assert len(docs) == 2 and all(d["training_data"]["files"] == 1 for d in docs), docs


@case("real_footage.py")
def _real_footage(s: Smoke) -> None:
    """On the vendored real clip alone (given on the command line, so ../shared/real/ is
    not read), with the flow baseline fitted on the tiny flow dataset beside the model."""
    clip = fixture_path(TREE_VIDEO)
    out = s.run(clip, "--stills", "--flow-baseline", s.fixture("tiny_flow_dataset"))
    rows = table_rows(out)
    assert [r[:2] for r in rows] == [
        ["tree_window.mp4", "default"],
        ["still of tree_window.mp4", "default"],
        ["tree_window.mp4", "default"],
        ["tree_window.mp4", "flow baseline"],
    ], out
    assert re.fullmatch(r"\d+ of \d+", rows[0][2]) and rows[0][6] != "–", out  # its crown found


@case("site/summarise.py")
def _site_summarise(s: Smoke) -> None:
    run = s.fixture("site_run")
    out = s.run(run)
    res = json.loads((run / "results.json").read_text())
    assert res["segments"] >= 1 and set(res["mae_kmh"]) == {"shipped", "calibrated", "scaled", "finetuned"}
    assert "scale" in res["cal_scale"]
    rows = table_rows(out)
    assert [r[-1] for r in rows] == ["X", "≤ 0.8·X", "≤ 0.8·X", "≤ 0.7·X"], out
    assert (run / "results.md").read_text() == out.removesuffix("\n")


@case("watch/soak.py")
def _watch_soak(s: Smoke) -> None:
    """Six seconds of the vendored clip looped and served over RTSP (GStreamer, loopback)."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    s.run(
        "--minutes", 0.1, "--sample-s", 2, "--clip", fixture_path(TREE_VIDEO), "--out", s.tmp / "soak", "--port", port
    )
    doc = json.loads((s.tmp / "soak" / "soak.json").read_text())
    assert doc["rows"] >= 1 and doc["expected_rows"] == 2 and doc["rss_mib_end"] > 0, doc
    assert len(pd.read_csv(s.tmp / "soak" / "rss.csv")) >= 2


# --------------------------------------------------------------------------- the tests
def _scripts() -> list[str]:
    return sorted(p.relative_to(BENCH).as_posix() for p in BENCH.rglob("*.py") if p.name not in HELPERS)


@pytest.mark.parametrize("script", sorted(CASES))
def test_benchmark_runs_at_its_smallest_size(script, tmp_path, request):
    CASES[script](Smoke(script, tmp_path, request))


def test_every_benchmark_script_has_a_smoke_test():
    """A new script under benchmarks/ needs a case here (or an entry in COVERED_ELSEWHERE)."""
    scripts = _scripts()
    missing = [s for s in scripts if s not in CASES and s not in COVERED_ELSEWHERE]
    assert not missing, f"benchmark scripts without a smoke test (add a case to {Path(__file__).name}): {missing}"
    stale = sorted((set(CASES) | set(COVERED_ELSEWHERE)) - set(scripts))
    assert not stale, f"smoke tests of scripts that are gone: {stale}"
    assert not set(CASES) & set(COVERED_ELSEWHERE)
    for script, test in COVERED_ELSEWHERE.items():  # the other module does run it
        assert script in (ROOT / test).read_text(), f"{test} does not name {script}"
