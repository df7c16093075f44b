preset: phase2
days: 200
minutes: 0.1
fps: 10
width: 640
height: 360
seed: 101
species: [broadleaf, conifer, slender, spruce, palm]
start_date: 2024-01-01
end_date: 2024-12-31
