"""Simulator v2 judged against real footage: `windcam inspect motion` (crown box and camera
offset from the truth) on phase1 campaigns must give the statistics real trees give.

The acceptance campaigns (slow: ~10 min each on 2 cores) are 8 one-minute sessions at
640x360 from calm to > 40 km/h, once with the default randomisation and once broadleaf in
full leaf. Passers-by and defocus episodes (the dataset filters' test events, which
`inspect motion` does not filter) are off. A short campaign runs in CI.
"""

from __future__ import annotations

import pytest

from windcam.inspect.campaign import CALM_KMH, REALISM_CHECKS, WINDY_KMH, inspect_sim
from windcam.sim import SimConfig, run_sim

BASE = dict(preset="phase1", days=8, minutes=1.0, seed=11, width=640, height=360, day_mean_range_kmh=(2, 48),
            occluders_per_min=0, defocus_per_min=0)
CAMPAIGNS = {"default": {}, "broadleaf-full-leaf": {"species": ["broadleaf"], "leaf_density_range": (1.0, 1.0)}}


@pytest.fixture(scope="module", params=sorted(CAMPAIGNS))
def campaign(request, tmp_path_factory):
    out = tmp_path_factory.mktemp(request.param) / "sim"
    run_sim(SimConfig(**BASE, **CAMPAIGNS[request.param]), out)
    return inspect_sim(out)


def _group(result, group):
    s = result.sessions
    return {"all": s, "windy": s[s["mean_wind_kmh"] >= WINDY_KMH], "calm": s[s["mean_wind_kmh"] < CALM_KMH]}[group]


@pytest.mark.slow
def test_campaign_spans_calm_to_windy(campaign):
    winds = campaign.sessions["mean_wind_kmh"]
    assert len(winds) >= 8 and winds.min() < CALM_KMH and winds.max() > 40


@pytest.mark.slow
@pytest.mark.parametrize("check", REALISM_CHECKS, ids=[f"{c[0]}-{c[3]}" for c in REALISM_CHECKS])
def test_statistic_within_real_range(campaign, check):
    column, low, high, group = check
    rows = _group(campaign, group)
    assert len(rows) >= 1
    outside = rows[~rows[column].between(low, high)]
    assert outside.empty, outside[["video", "mean_wind_kmh", column]].to_string()


@pytest.mark.slow
def test_background_moves_in_a_third_of_sessions(campaign):
    assert (campaign.sessions["background_over_crown"] >= 0.15).mean() >= 1 / 3


@pytest.mark.slow
def test_crown_flow_tracks_wind(campaign):
    assert campaign.spearman >= 0.7


def test_short_campaign_looks_real(tmp_path):
    """CI-sized: a calm and a windy 40 s session, broadleaf in full leaf, on the rows a
    40 s clip measures reliably; the slow tests above assert every row on the acceptance
    campaigns."""
    cfg = SimConfig(**(BASE | {"days": 2, "minutes": 40 / 60, "day_mean_range_kmh": (3, 40), "seed": 5,
                               "species": ["broadleaf"], "leaf_density_range": (1.0, 1.0), "fps": 30}))
    result = inspect_sim(run_sim(cfg, tmp_path / "sim").out)
    s = result.sessions.sort_values("mean_wind_kmh")
    calm, windy = s.iloc[0], s.iloc[-1]
    assert calm["mean_wind_kmh"] < CALM_KMH and windy["mean_wind_kmh"] >= WINDY_KMH
    assert calm["crown_flow_px_s"] >= 0.4
    assert windy["crown_flow_px_s"] > 3 * calm["crown_flow_px_s"]
    assert 0.15 <= windy["coherence"] <= 0.45 and windy["left_right_corr"] >= 0.5
    assert windy["low_band_share"] >= 0.35
    assert (s["saturation"] <= 75).all() and (s["blockiness"] <= 1.12).all()
