# The storm campaign of the reader benchmark (benchmarks/estimate/reader.py, docs/results.md):
# 6 days x 30 s of day means 45-100 km/h (Beaufort 6-10), 60 % cheap cameras, seed 931.
preset: phase2
days: 6
minutes: 0.5
seed: 931
width: 640
height: 360
vehicle_speed_mps: 0
start_date: 2025-07-01
end_date: 2025-12-31
day_mean_range_kmh: [45, 100]
randomize:
  capture:
    share: 0.6
