# A small phase-1 campaign (about a minute on 2 cores): 14 days x 0.5 min at 640x360.
# windcam sim --config examples/sim_small.yaml --out examples/quickstart/sim
preset: phase1
days: 14
minutes: 0.5
seed: 42
width: 640
height: 360
