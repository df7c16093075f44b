# The crown-size measurement (benchmarks/estimate/crown_size.py): a fixed-camera phase2 campaign
# at a seed of its own, 6 days x 30 s at 640x360 (36 crowns; ~3 min to render on 2 cores).
preset: phase2
days: 6
minutes: 0.5
seed: 907
width: 640
height: 360
fps: 30
vehicle_speed_mps: 0
start_date: 2025-07-01
end_date: 2025-12-31
