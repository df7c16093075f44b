# The gradient-boosted reader's training campaign 'palms' (benchmarks/motion/run_gbm.sh, docs/models.md):
# 24 fixed-camera days x 30 s at 480x270, 15 fps, of palms and spruces beside broadleaves, calm to
# storm (day means 1.5-100 km/h), half of them filmed by cheap cameras.
preset: phase2
days: 24
minutes: 0.5
seed: 929
width: 480
height: 270
fps: 15
vehicle_speed_mps: 0
start_date: 2024-01-15
end_date: 2024-12-20
species: [palm, spruce, broadleaf]
day_mean_range_kmh: [1.5, 100]
randomize:
  capture:
    share: 0.5
