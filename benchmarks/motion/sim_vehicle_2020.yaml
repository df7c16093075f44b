# Moving-camera training crowns for the motion model (docs/results.md, "The vehicle"):
# sim_vehicle.yaml's drives (multi-tree scenes seen from a vehicle at 6 m/s, every
# species, bare to full leaf, the default look randomisation) on days of 2020
# (sim_vehicle.yaml has 2022, sim_vehicle_2021.yaml 2021), so that no day meets the tripod
# campaign (sim.yaml, 2023-2024) or the 2025 evaluation campaigns; run_moving_more.sh cuts
# its crowns with crown_tracks.py.
preset: phase2
days: 120
minutes: 0.25
seed: 39
width: 640
height: 360
fps: 30
vehicle_speed_mps: 6
species: [broadleaf, conifer, slender, spruce, palm]
start_date: 2020-01-01
end_date: 2020-12-31
leaf_density_range: [0.0, 1.0]
day_mean_range_kmh: [2, 50]
