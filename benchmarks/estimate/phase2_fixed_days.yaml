# The many-days variant of phase2_fixed.yaml (docs/results.md): 150 recording days of 12 s
# (four 2.7 s segments each) instead of 12 of a minute, so that a bootstrap over days
# resolves the fused and the per-tree MAE as separate intervals -- between-day spread, not
# the segment count, sets their width. Fresh seed, days in the second half of 2025 (no
# model saw them), 8 crowns of mixed species, fixed camera.
preset: phase2
days: 150
minutes: 0.2
seed: 905
width: 640
height: 360
fps: 30
vehicle_speed_mps: 0
start_date: 2025-07-01
end_date: 2025-12-31
