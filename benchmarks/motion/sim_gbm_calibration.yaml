# The gradient-boosted reader's interval calibration (benchmarks/motion/run_gbm.sh, docs/models.md):
# a fixed-camera phase2 campaign of its own seed, 12 days x 30 s at 640x360, the simulator's
# default winds and look; read by `benchmarks/estimate/reader.py --calibrate 0.9`.
preset: phase2
days: 12
minutes: 0.5
seed: 928
width: 640
height: 360
fps: 30
vehicle_speed_mps: 0
start_date: 2025-01-10
end_date: 2025-06-20
