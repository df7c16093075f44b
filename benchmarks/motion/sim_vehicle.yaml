# Moving-camera training crowns for the motion model (docs/models.md): multi-tree scenes
# seen from a vehicle at 6 m/s, every species, bare to full leaf, the default look
# randomisation; days of 2022, so that no day meets the tripod campaign (sim.yaml, 2023-2024)
# or the 2025 evaluation campaigns. benchmarks/motion/crown_tracks.py cuts each crown the
# estimate tracks into its own video, its window following the crown as
# windcam estimate's moving-camera window does.
preset: phase2
days: 120
minutes: 0.25
seed: 37
width: 640
height: 360
fps: 30
vehicle_speed_mps: 6
species: [broadleaf, conifer, slender, spruce, palm]
start_date: 2022-01-01
end_date: 2022-12-31
leaf_density_range: [0.0, 1.0]
day_mean_range_kmh: [2, 50]
