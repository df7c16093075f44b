preset: phase1
days: 120
minutes: 0.1
fps: 10
width: 480
height: 360
seed: 105
species: [broadleaf, conifer, spruce]
start_date: 2024-01-01
end_date: 2024-12-31
randomize:
  crown_px: [280, 360]
