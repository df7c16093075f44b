preset: phase2
days: 60
minutes: 0.1
fps: 10
width: 640
height: 360
seed: 901
species: [broadleaf, conifer, slender, spruce, palm]
start_date: 2025-01-01
end_date: 2025-12-31
