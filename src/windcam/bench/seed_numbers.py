"""The seed thesis's published numbers (Chapter 5, Appendix A), printed beside ours."""

from __future__ import annotations

#: Table 5.1: per class (precision, recall, F1, support), test N = 5,740; macro avg last.
TABLE_5_1 = [("0–5", 0.47, 0.98, 0.63, 120), ("5–10", 0.70, 0.78, 0.74, 280), ("10–15", 0.84, 0.66, 0.74, 1140),
             ("15–20", 0.73, 0.52, 0.61, 1720), ("20–25", 0.61, 0.72, 0.66, 1280), ("25–30", 0.68, 0.83, 0.75, 685),
             ("30–35", 0.67, 0.81, 0.73, 350), ("≥ 35", 0.52, 0.98, 0.68, 165)]
TABLE_5_1_MACRO = (0.65, 0.78, 0.69, 5740)

#: Table 5.2 (Phase 1): accuracy %, MAE, RMSE km/h, R².
TABLE_5_2 = {"random classifier": {"accuracy": 12.5}, "phase1-cnn": {"accuracy": 68.1, "mae_kmh": 9.54,
                                                                     "rmse_kmh": 19.73, "r2": 0.44}}

#: Table 5.3 (Phase 2 test).
TABLE_5_3 = {"mae_kmh": 1.56, "rmse_kmh": 2.01, "mape_pct": 29.2, "pearson_r": 0.985, "bin_accuracy": 0.710,
             "n": 4000}

#: Table 5.4 (ablation), MAE km/h.
TABLE_5_4 = {"per tree, grey only": 2.88, "per tree, + flow": 2.34, "segment mean, + flow": 1.70,
             "segment weighted, + flow": 1.56}

#: §5.2.3: the maximum operator's bias, km/h.
MAX_BIAS_KMH = 1.08

#: Table 5.5: regime → (MAE km/h, segments).
TABLE_5_5 = {"0–10": (1.21, 820), "10–20": (1.32, 1340), "20–35": (1.68, 1280), "> 35": (2.41, 560),
             "overall": (1.56, 4000)}

#: Table A.3: (lr, batch) → validation MAE km/h.
TABLE_A_3 = {(1e-3, 16): 11.82, (1e-3, 32): 11.24, (1e-4, 16): 10.15, (1e-4, 32): 9.87, (1e-5, 32): 10.63}

#: Table 4.5: partition → (days, segments).
TABLE_4_5 = {"val": ("~30 % of days", "~1 800"), "test": ("final 3 days", "4 000")}

#: §5.2.2: detector mAP@50 on the validation split.
DETECTOR_MAP50 = 0.934
