"""`windcam inspect sim`: every session of a simulated campaign measured, with the truth's
crown box and camera offset, and checked against the real ranges."""

from __future__ import annotations

import json

import pytest

from windcam.cli import main
from windcam.errors import VideoError
from windcam.inspect.campaign import check_realism, inspect_sim
from windcam.sim import SimConfig, run_sim


@pytest.fixture(scope="module")
def tiny_sim(tmp_path_factory):
    out = tmp_path_factory.mktemp("tiny") / "sim"
    run_sim(SimConfig(preset="phase1", days=2, minutes=0.25, seed=3, width=320, height=180, fps=24,
                      day_mean_range_kmh=(3, 35), occluders_per_min=0, defocus_per_min=0), out)
    return out


def test_one_row_per_session_with_every_statistic(tiny_sim):
    result = inspect_sim(tiny_sim)
    s = result.sessions
    assert len(s) == 2 and {"coherence", "low_band_share", "blockiness", "light", "crf"} <= set(s.columns)
    assert s["mean_wind_kmh"].min() < 6 and s["mean_wind_kmh"].max() > 25
    assert (result.windows.groupby("video").size() >= 10).all()  # 2.7 s windows, 1 s stride over 15 s
    lines = check_realism(result)
    assert all(" expected " in line for line in lines)


def test_cli_prints_the_table_and_json(tiny_sim, capsys):
    assert main(["inspect", "sim", str(tiny_sim), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["sessions"]) == 2 and "spearman_flow_wind" in doc
    assert main(["inspect", "sim", str(tiny_sim)]) == 0
    out = capsys.readouterr().out
    assert "Spearman" in out
    header = next(line for line in out.splitlines() if line.lstrip().startswith("video"))
    assert "…" not in out and "displacement peak hz" in header and "blockiness" in header  # off a terminal: whole


def test_not_a_sim_folder(tmp_path):
    with pytest.raises(VideoError, match=r"scene\.json"):
        inspect_sim(tmp_path)
