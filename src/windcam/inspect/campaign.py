"""Realism of a simulated campaign: ``windcam inspect motion`` on every session, with the
crown box and camera offset taken from the simulator's truth, and the acceptance ranges
of real footage (issue "Simulator v2"; figures in ``docs/simulator.md``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from windcam.clips import ClipSpec
from windcam.detect.boxes import int_xyxy
from windcam.errors import VideoError
from windcam.inspect.motion import MotionParams, inspect_motion, read_footage
from windcam.progress import Progress, ProgressUpdate

__all__ = ["CampaignRealism", "check_realism", "inspect_sim"]


@dataclass(frozen=True)
class CampaignRealism:
    """Per-session statistics and the pooled flow-vs-wind windows of a campaign."""

    sessions: pd.DataFrame  # one row per video
    windows: pd.DataFrame  # video, true_wind_kmh, crown_flow_px_s per clip window

    @property
    def spearman(self) -> float:
        """Spearman ρ between window mean crown flow and true local wind, all sessions."""
        w = self.windows.dropna()
        return float(stats.spearmanr(w["crown_flow_px_s"], w["true_wind_kmh"]).statistic) if len(w) > 2 else math.nan


_CROWN_COLUMNS = ("crown_flow_px_s", "moving_share", "coherence", "left_right_corr", "low_band_share",
                  "peak_over_median_hi", "displacement_peak_hz", "displacement_slope", "saturation", "value",
                  "value_std")


def _session(sim: Path, session: dict, clip: ClipSpec, params: MotionParams) -> tuple[dict, pd.DataFrame]:
    from windcam.sim.truth import read_truth

    video = sim / "videos" / session["video"]
    truth = read_truth(sim / "truth" / (Path(session["video"]).stem + ".csv.gz"))
    tree = truth[truth["tree_id"] == truth["tree_id"].min()]
    box = int_xyxy(np.round(tree[["x1", "y1", "x2", "y2"]].median().to_numpy()))
    n = int(session["n_frames"])
    per_frame = truth.groupby("frame")
    cam = per_frame[["cam_dx_px", "cam_dy_px"]].first().reindex(np.arange(n)).ffill().fillna(0.0).to_numpy()
    footage = read_footage(video, params)
    report = inspect_motion(footage, [box], camera_px=cam, params=params, video=video.name)
    crown = report.crowns[0]
    wind = per_frame["wind_kmh"].mean().reindex(np.arange(n)).to_numpy()
    ranges = clip.frame_ranges(footage.grey.shape[0], footage.fps)
    flow = crown.flow_px_s
    windows = pd.DataFrame({
        "video": video.name,
        "true_wind_kmh": [float(np.nanmean(wind[a:b])) for a, b in ranges],
        "crown_flow_px_s": [float(flow[a: max(b - 1, a + 1)].mean()) for a, b in ranges]})
    look = session.get("look", {})
    row = {"video": video.name, "mean_wind_kmh": float(np.nanmean(wind)), "light": look.get("light"),
           "ground": look.get("ground"), "fps": session["fps"], "crf": look.get("crf"),
           "species": session["trees"][0]["species"], "crown_px": box[3] - box[1]}
    row |= {k: getattr(crown, k) for k in _CROWN_COLUMNS}
    row |= {"background_over_crown": report.background_over_crown, "camera_path_std_px": report.camera_path_std_px,
            "sky_blue_minus_red": report.sky_blue_minus_red, "blockiness": report.blockiness}
    return row, windows


def inspect_sim(sim_dir: str | Path, *, params: MotionParams | None = None,
                progress: Progress | None = None) -> CampaignRealism:
    """Run the motion statistics on every session of a ``windcam sim`` output folder
    (phase1: one tree per video)."""
    sim = Path(sim_dir)
    scene_path = sim / "scene.json"
    if not scene_path.is_file():
        raise VideoError(f"{sim}: no scene.json; give the folder a `windcam sim` run wrote")
    scene = json.loads(scene_path.read_text())
    clip = ClipSpec(**scene["config"].get("clip", {}))
    p = params or MotionParams()
    rows, windows = [], []
    sessions = scene["sessions"]
    for k, session in enumerate(sessions):
        row, w = _session(sim, session, clip, p)
        rows.append(row)
        windows.append(w)
        if progress:
            progress(ProgressUpdate("inspect", k + 1, len(sessions), {"video": session["video"]}))
    return CampaignRealism(pd.DataFrame(rows), pd.concat(windows, ignore_index=True))


#: The acceptance ranges (real footage) — (column, low, high, sessions it applies to).
REALISM_CHECKS: tuple[tuple[str, float, float, str], ...] = (
    ("low_band_share", 0.35, math.inf, "windy"),
    ("peak_over_median_hi", 0.0, 30.0, "windy"),
    ("coherence", 0.15, 0.45, "windy"),
    ("left_right_corr", 0.5, 1.0, "windy"),
    ("displacement_peak_hz", 0.15, 0.8, "all"),
    ("displacement_slope", -4.5, -1.0, "all"),
    ("saturation", 0.0, 75.0, "all"),
    ("blockiness", 0.0, 1.12, "all"),
    ("crown_flow_px_s", 0.4, math.inf, "calm"),
)
WINDY_KMH = 20.0
CALM_KMH = 5.0


def check_realism(result: CampaignRealism) -> list[str]:
    """Every acceptance range a session misses, as lines (empty: all hold)."""
    s = result.sessions
    groups = {"all": s, "windy": s[s["mean_wind_kmh"] >= WINDY_KMH], "calm": s[s["mean_wind_kmh"] < CALM_KMH]}
    out = []
    for col, lo, hi, group in REALISM_CHECKS:
        for r in groups[group].itertuples():
            v = getattr(r, col)
            if not (lo <= v <= hi):
                out.append(f"{r.video} ({r.mean_wind_kmh:.1f} km/h): {col} = {v:.3f}, expected {lo}..{hi}")
    share = float((s["background_over_crown"] >= 0.15).mean())
    if share < 1 / 3:
        out.append(f"background/crown flow >= 0.15 in {share:.0%} of sessions, expected at least a third")
    rho = result.spearman
    if not rho >= 0.7:
        out.append(f"Spearman rho(window crown flow, true wind) = {rho:.3f}, expected >= 0.7")
    return out
