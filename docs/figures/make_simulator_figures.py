"""Regenerate the figures of docs/simulator.md (deterministic; ~1 minute).

    python docs/figures/make_simulator_figures.py
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from windcam.sim import SimConfig, run_sim
from windcam.sim.trees import SPECIES, simulate_motion
from windcam.sim.wind import turbulence

IMG = Path(__file__).resolve().parents[1] / "img"

BEAUFORT = [(0, 5, "near still"), (12, 19, "leaves, twigs"), (20, 28, "small branches"),
            (29, 38, "small trees sway"), (39, 49, "large branches"), (50, 62, "whole trees")]


def displacement_plot() -> None:
    fps = 30.0
    winds = np.arange(0.5, 60.5, 2.5)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), dpi=110, sharey=False)
    for ax, what in zip(axes, ("crown", "branches", "flutter"), strict=True):
        for name, sp in SPECIES.items():
            for dens, ls in ((1.0, "-"), (0.0, "--")):
                vals = []
                for w in winds:
                    rng = np.random.default_rng(0)
                    n = int(180 * fps)
                    u = np.maximum(w + turbulence(rng, n, 1 / fps, mean_kmh=w, sigma_kmh=0.2 * w), 0)
                    m = simulate_motion(rng, u, 1 / fps, sp, leaf_density=dens, n_patches=5)
                    if what == "crown":
                        vals.append(np.sqrt(np.mean(m.crown_dx**2)))
                    elif what == "branches":
                        vals.append(np.sqrt(np.mean((m.patch_dx - m.patch_dx.mean(axis=1, keepdims=True)) ** 2)))
                    else:
                        vals.append(float(np.sqrt(np.mean(m.flutter**2))))
                ax.plot(winds, vals, ls, label=f"{name} ({'full' if dens else 'bare'})")
        for lo, hi, label in BEAUFORT:
            ax.axvspan(lo, hi, color="0.9", zorder=0)
            ax.text((lo + hi) / 2, ax.get_ylim()[1] * 0.02, label, rotation=90, fontsize=7, ha="center", va="bottom")
        ax.set_xlabel("mean wind (km/h), turbulence intensity 0.2")
        ax.set_title({"crown": "RMS crown-tip displacement (lean + sway)",
                      "branches": "RMS patch motion (branches, leaf clusters)",
                      "flutter": "RMS leaf flutter"}[what], fontsize=10)
        ax.set_ylabel("pixels (crown 400 px tall)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(IMG / "sim_displacement.png")
    plt.close(fig)


def species_sheet() -> None:
    """Every species under the three lights, each drawn at a 300 px crown over a grey card."""
    import cv2

    from windcam.sim.look import LIGHTS
    from windcam.sim.sprites import make_sprite

    fig, axes = plt.subplots(3, len(SPECIES), figsize=(2.4 * len(SPECIES), 8), dpi=100)
    for r, light in enumerate(("sunny", "overcast", "dusk")):
        for c, (name, sp) in enumerate(SPECIES.items()):
            s = make_sprite(np.random.default_rng(c), sp, crown_px=300, leaf_density=1.0, light=LIGHTS[light])
            a = s.rgba[..., 3:] / 255.0
            img = (s.rgba[..., :3] * a + np.array([175, 185, 195]) * (1 - a)).astype(np.uint8)
            axes[r, c].imshow(cv2.resize(img, (img.shape[1] // 2, img.shape[0] // 2), interpolation=cv2.INTER_AREA))
            axes[r, c].set_axis_off()
            axes[r, c].set_title(f"{name}, {light}", fontsize=8)
    fig.tight_layout()
    fig.savefig(IMG / "sim_species.png")
    plt.close(fig)


def previews() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        run_sim(SimConfig(preset="phase1", days=1, minutes=0.2, seed=42, leaf_density_range=(1, 1),
                          day_mean_range_kmh=(25, 25), randomize={"crown_px": (320, 320)}),
                Path(tmp) / "p1", preview=IMG / "sim_preview_phase1.png")
        run_sim(SimConfig(preset="phase2", days=1, minutes=0.1, seed=42, leaf_density_range=(0.6, 0.6),
                          day_mean_range_kmh=(25, 25)), Path(tmp) / "p2", preview=IMG / "sim_preview_phase2.png")
        backdrop = Path(__file__).resolve().parents[2] / "tests" / "data" / "video" / "tree_window.mp4"
        run_sim(SimConfig(preset="photo", backdrop=backdrop, days=1, minutes=0.2, seed=42,
                          day_mean_range_kmh=(30, 30)), Path(tmp) / "ph", preview=IMG / "sim_preview_photo.png")


if __name__ == "__main__":
    IMG.mkdir(parents=True, exist_ok=True)
    displacement_plot()
    species_sheet()
    previews()
