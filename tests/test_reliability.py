"""Every case of tests/reliability_cases.py: exit code, message, no traceback, no hang, no
left-over or temporary file; and SIGTERM in the middle of long commands."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

from tests.reliability_cases import CASES, FAILED_START_S, run_case
from windcam.io import TEMP_MARK


def leftovers(folder) -> list[str]:
    return [str(p) for p in folder.rglob("*") if TEMP_MARK in p.name or p.name.endswith((".tmp", ".part"))]


@pytest.mark.parametrize("case", CASES, ids=[f"{c.group}: {c.what}" for c in CASES])
def test_bad_input(case, tmp_path):
    proc, seen = run_case(case, tmp_path)
    assert proc.returncode == case.code, seen
    assert case.expect in seen, seen
    assert "Traceback" not in proc.stderr
    assert proc.wall_s <= case.within_s, f"took {proc.wall_s:.1f} s, more than {case.within_s:g} s"
    assert leftovers(tmp_path) == []
    for rel in case.absent:
        assert not (tmp_path / rel).exists(), rel
    command = proc.args[3] if len(proc.args) > 3 else ""  # [python, -m|-c, module|code, command, …]
    if case.code and command in ("estimate", "watch"):  # every failed start of the two: fast, and nothing left
        assert proc.wall_s <= FAILED_START_S, f"a failed start took {proc.wall_s:.1f} s"
        assert proc.new_out is None or not proc.new_out.exists(), f"a failed start left {proc.new_out}"
    if case.code:
        errors = [line for line in proc.stderr.splitlines() if line.startswith("error:")]
        assert len(errors) <= 1  # one line per error, never a wrapped paragraph


def test_the_cases_tested_elsewhere_name_tests_that_exist():
    from tests.reliability_cases import ELSEWHERE, ROOT

    for _, _, _, _, test in ELSEWHERE:
        path, _, name = test.partition("::")
        assert (ROOT / path).is_file(), test
        assert not name or f"def {name}(" in (ROOT / path).read_text(encoding="utf-8"), test


def test_the_documented_table_lists_every_case():
    from tests.reliability_cases import ROOT

    text = (ROOT / "docs" / "reliability.md").read_text(encoding="utf-8")
    assert len(CASES) >= 30 and all(f"| {k} |" in text for k in range(1, len(CASES) + 1))


def start(args, cwd):
    return subprocess.Popen([sys.executable, "-m", "windcam.cli", *args], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def wait_for(predicate, proc, timeout_s=120.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return
        if proc.poll() is not None:
            pytest.fail(f"the command ended before it could be interrupted: {proc.stderr.read()}")
        time.sleep(0.02)
    proc.kill()
    pytest.fail("the command never reached the point to interrupt")


def test_sigterm_during_sim_leaves_nothing_and_a_rerun_completes(tmp_path):
    args = ["sim", "--days", "3", "--minutes", "0.2", "--size", "320x180", "--out", "sim"]
    proc = start(args, tmp_path)
    wait_for(lambda: any(TEMP_MARK in p.name and p.suffix == ".mp4" for p in tmp_path.rglob("*")), proc)
    time.sleep(0.3)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 143 and "terminated" in err and "Traceback" not in err
    assert leftovers(tmp_path) == []
    again = subprocess.run([sys.executable, "-m", "windcam.cli", *args], cwd=tmp_path, capture_output=True, text=True,
                           timeout=300, check=False)
    assert again.returncode == 0, again.stderr
    assert len(list((tmp_path / "sim" / "videos").glob("*.mp4"))) == 3 and (tmp_path / "sim" / "scene.json").is_file()


def test_sigterm_during_dataset_build_then_resume(tmp_path):
    sim = ["sim", "--days", "3", "--minutes", "0.3", "--size", "320x180", "--out", "sim"]
    assert subprocess.run([sys.executable, "-m", "windcam.cli", *sim], cwd=tmp_path, capture_output=True,
                          timeout=300, check=False).returncode == 0
    (tmp_path / "ds.yaml").write_text("videos: [sim/videos/*.mp4]\nstation: [sim/station/en_*.csv]\n"
                                      "blur_threshold: 0\n")
    build = ["dataset", "build", "ds.yaml", "--out", "ds"]
    proc = start(build, tmp_path)
    wait_for(lambda: len(list(tmp_path.glob("ds/.work/*/result.json"))) >= 1, proc)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 143 and "Traceback" not in err
    assert leftovers(tmp_path) == [] and not (tmp_path / "ds" / "clips_metadata.csv").exists()
    again = subprocess.run([sys.executable, "-m", "windcam.cli", *build], cwd=tmp_path, capture_output=True,
                           text=True, timeout=300, check=False)
    assert again.returncode == 1 and "(--resume)" in again.stderr
    done = subprocess.run([sys.executable, "-m", "windcam.cli", *build, "--resume"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "ds" / "clips_metadata.csv").is_file()


def test_progress_lines_when_not_a_terminal(tmp_path):
    """stderr is a pipe here: one plain line per video instead of bars or silence."""
    args = ["sim", "--days", "2", "--minutes", "0.05", "--size", "96x64", "--out", "sim"]
    proc = subprocess.run([sys.executable, "-m", "windcam.cli", *args], cwd=tmp_path, capture_output=True, text=True,
                          timeout=120, check=False, env={**os.environ, "TERM": "dumb"})
    lines = [line for line in proc.stderr.splitlines() if line.startswith("rendering: ")]
    assert proc.returncode == 0 and len(lines) >= 2 and all("Z.mp4" in line for line in lines)


def test_dask_workers_are_quiet_and_skips_are_reported_once(tmp_path):
    import shutil

    from tests.reliability_cases import TREE, _station

    shutil.copy(TREE, tmp_path / "20240501T120000Z.mp4")
    shutil.copy(TREE, tmp_path / "tree_window.mp4")  # no time in its name: skipped
    _station(tmp_path)
    (tmp_path / "c.yaml").write_text("videos: ['*.mp4']\nstation: [wind.csv]\n")
    proc = subprocess.run([sys.executable, "-m", "windcam.cli", "dataset", "build", "c.yaml", "--workers", "2",
                           "--out", "ds"], cwd=tmp_path, capture_output=True, text=True, timeout=180, check=False,
                          env={**os.environ, "COLUMNS": "250"})
    assert proc.returncode == 0, proc.stderr
    assert "INFO" not in proc.stderr and "distributed" not in proc.stderr
    assert proc.stderr.count("tree_window.mp4: no UTC start time") == 1
    assert len(proc.stderr.splitlines()) <= 6


@pytest.mark.slow
def test_examples_quickstart_runs_as_shipped(tmp_path):
    import shutil

    from tests.reliability_cases import ROOT

    examples = tmp_path / "examples"
    shutil.copytree(ROOT / "examples", examples, ignore=shutil.ignore_patterns("quickstart"))
    windcam = shutil.which("windcam") or str(ROOT / ".venv" / "bin" / "windcam")
    proc = subprocess.run(["bash", str(examples / "quickstart.sh")], capture_output=True, text=True, timeout=900,
                          check=False, env={**os.environ, "WINDCAM": windcam})
    assert proc.returncode == 0, proc.stderr
    assert (examples / "quickstart" / "dataset" / "clips_metadata.csv").is_file()
    per_tree = pd.read_csv(examples / "quickstart" / "site_dataset" / "clips_metadata.csv")
    assert per_tree["crown_id"].nunique() >= 2 and set(per_tree["split"]) == {"train", "val", "test"}


def test_two_estimates_into_one_folder_the_second_is_refused_the_first_completes(tmp_path):
    """Run A holds the folder (stopped mid-run with SIGSTOP, so the timing is certain); run B
    into the same folder is refused with one line; A then completes with all its files."""
    from tests.reliability_cases import TREE
    from windcam.io import LOCK_NAME

    args = ["estimate", str(TREE), "--start-utc", "2024-05-01T12:00:00Z", "--out", "e"]
    first = start(args, tmp_path)
    wait_for(lambda: (tmp_path / "e" / LOCK_NAME).exists(), first)
    first.send_signal(signal.SIGSTOP)
    try:
        second = subprocess.run([sys.executable, "-m", "windcam.cli", *args], cwd=tmp_path, capture_output=True,
                                text=True, timeout=120, check=False)
    finally:
        first.send_signal(signal.SIGCONT)
    assert second.returncode == 2, second.stderr
    errors = [line for line in second.stderr.splitlines() if line.strip()]
    assert len(errors) == 1 and "another windcam run (windcam estimate, pid" in errors[0], second.stderr
    _, err = first.communicate(timeout=120)
    assert first.returncode == 0, err
    names = sorted(p.name for p in (tmp_path / "e").iterdir())
    assert names == ["annotated.mp4", "crowns.json", "crowns.png", "report.html", "segments.csv", "segments.json",
                     "series.png", "trees.csv"], names
    assert leftovers(tmp_path) == []


def test_an_earlier_estimate_is_kept_unless_overwrite_then_replaced_whole(tmp_path):
    from tests.reliability_cases import TREE, _station

    _station(tmp_path)
    base = [sys.executable, "-m", "windcam.cli", "estimate", str(TREE), "--start-utc", "2024-05-01T12:00:00Z",
            "--no-video", "--out", "e"]
    scored = subprocess.run([*base, "--station", "wind.csv"], cwd=tmp_path, capture_output=True, text=True,
                            timeout=120, check=False)
    assert scored.returncode == 0 and (tmp_path / "e" / "scatter.png").is_file(), scored.stderr
    again = subprocess.run(base, cwd=tmp_path, capture_output=True, text=True, timeout=120, check=False)
    assert again.returncode == 2 and "holds an earlier estimate run" in again.stderr and "(--overwrite)" in again.stderr
    replaced = subprocess.run([*base, "--overwrite"], cwd=tmp_path, capture_output=True, text=True, timeout=120,
                              check=False)
    assert replaced.returncode == 0, replaced.stderr
    assert not (tmp_path / "e" / "scatter.png").exists()  # the earlier run's plot went with it
    assert "station_wind_kmh" not in pd.read_csv(tmp_path / "e" / "segments.csv").columns


def test_ctrl_c_says_so_in_one_line_and_leaves_nothing(tmp_path):
    args = ["sim", "--days", "3", "--minutes", "0.2", "--size", "320x180", "--out", "sim"]
    proc = start(args, tmp_path)
    wait_for(lambda: any(TEMP_MARK in p.name and p.suffix == ".mp4" for p in tmp_path.rglob("*")), proc)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and "Traceback" not in err
    assert err.splitlines()[-1] == "interrupted (Ctrl-C); temporary files were removed"
    assert leftovers(tmp_path) == []
