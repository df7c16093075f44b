"""The bench's stage cache: keys follow the config sections a stage reads and its upstream
keys; a cached stage is skipped; an interrupted stage continues in its folder; a folder of
another configuration is cleared."""

import pytest

from windcam.bench.runner import Stage, plan, run_stages, stage_keys
from windcam.errors import ConfigError


def _stages(calls):
    def make(name):
        def run(ctx, folder):
            calls.append(name)
            (folder / "work.txt").write_text(name)
            return {"name": name}
        return run

    return [Stage("a", ("x",), (), make("a")), Stage("b", ("y.z",), ("a",), make("b")),
            Stage("c", (), ("b",), make("c")), Stage("d", ("w",), (), make("d"))]


def test_keys_change_with_what_a_stage_reads_and_downstream_only():
    calls = []
    base = {"x": 1, "y": {"z": 2, "other": 3}, "w": 0}
    k0 = stage_keys(_stages(calls), base)
    k1 = stage_keys(_stages(calls), {**base, "y": {"z": 5, "other": 3}})
    assert k0["a"] == k1["a"] and k0["d"] == k1["d"]
    assert k0["b"] != k1["b"] and k0["c"] != k1["c"]  # c reads nothing but needs b
    k2 = stage_keys(_stages(calls), {**base, "y": {"z": 2, "other": 99}})
    assert k2 == k0  # a value no stage reads


def test_cached_stages_are_skipped_and_changes_rerun_downstream(tmp_path):
    calls = []
    cfg = {"x": 1, "y": {"z": 2}, "w": 0}
    runs = run_stages(_stages(calls), None, tmp_path, cfg)
    assert [r.status for r in runs] == ["ran"] * 4 and calls == ["a", "b", "c", "d"]
    calls.clear()
    assert {r.status for r in run_stages(_stages(calls), None, tmp_path, cfg)} == {"cached"} and calls == []
    run_stages(_stages(calls), None, tmp_path, {**cfg, "x": 7})
    assert calls == ["a", "b", "c"]


def test_interrupted_stage_keeps_its_folder_and_another_config_clears_it(tmp_path):
    calls = []
    cfg = {"x": 1, "y": {"z": 2}, "w": 0}
    keys = stage_keys(_stages(calls), cfg)
    folder = tmp_path / "a"
    folder.mkdir()
    (folder / ".stage-key").write_text(keys["a"] + "\n")
    (folder / "partial.bin").write_text("half done")  # an interrupted run of the same config
    run_stages(_stages(calls), None, tmp_path, cfg, wanted=["a"])
    assert (folder / "partial.bin").is_file()
    (tmp_path / ".stages" / "a.json").unlink()
    run_stages(_stages(calls), None, tmp_path, {**cfg, "x": 2}, wanted=["a"])
    assert not (folder / "partial.bin").exists() and (folder / "work.txt").is_file()


def test_plan_takes_what_a_stage_needs_and_rejects_unknown_names():
    stages = _stages([])
    assert [s.name for s in plan(stages, ["c"])] == ["a", "b", "c"]
    assert [s.name for s in plan(stages, None)] == ["a", "b", "c", "d"]
    with pytest.raises(ConfigError, match=r"unknown bench stage\(s\) nope; the stages are a, b, c, d"):
        plan(stages, ["nope"])


def test_rerun_forces_a_stage_and_everything_downstream(tmp_path):
    calls = []
    cfg = {"x": 1, "y": {"z": 2}, "w": 0}
    run_stages(_stages(calls), None, tmp_path, cfg)
    calls.clear()
    runs = run_stages(_stages(calls), None, tmp_path, cfg, rerun=["b"])
    assert calls == ["b", "c"] and [r.status for r in runs] == ["cached", "ran", "ran", "cached"]
    with pytest.raises(ConfigError, match="unknown bench stage"):
        run_stages(_stages(calls), None, tmp_path, cfg, rerun=["zz"])
