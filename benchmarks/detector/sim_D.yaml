preset: phase1
days: 150
minutes: 0.1
fps: 10
width: 480
height: 360
seed: 104
species: [broadleaf, conifer, slender, spruce, palm]
start_date: 2024-01-01
end_date: 2024-12-31
randomize:
  crown_px: [280, 360]
