# The phase2 evaluation of windcam estimate (docs/results.md): a fresh seed and days in
# the second half of 2025 -- the shipped detector trained on 2024 campaigns (seed 901's
# 2025 days were its held-out test) and the motion-cnn on 2024 phase1 sessions, so neither
# saw these days. 8 crowns of mixed species, fixed camera (the tripod case).
preset: phase2
days: 12
minutes: 1.0
seed: 903
width: 640
height: 360
fps: 30
vehicle_speed_mps: 0
start_date: 2025-07-01
end_date: 2025-12-31
