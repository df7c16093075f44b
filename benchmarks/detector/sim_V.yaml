# A fresh held-out campaign for the detector (issue #29): phase2 at the simulator's
# default randomisation, a seed and a year no training campaign uses.
preset: phase2
days: 60
minutes: 0.1
fps: 10
width: 640
height: 360
seed: 929
species: [broadleaf, conifer, slender, spruce, palm]
start_date: 2026-01-01
end_date: 2026-12-31
