# The gradient-boosted reader's training campaign 'cheap' (benchmarks/motion/run_gbm.sh, docs/models.md):
# 24 fixed-camera days x 30 s at 480x270, 15 fps.
preset: phase2
days: 24
minutes: 0.5
seed: 926
width: 480
height: 270
fps: 15
vehicle_speed_mps: 0
start_date: 2024-01-15
end_date: 2024-12-20
randomize:
  capture:
    share: 0.6
