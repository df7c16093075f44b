# The shipped example of windcam estimate (examples/phase2/): 30 s of a simulated phase2
# scene -- 8 crowns of mixed species from a fixed camera (the case the shipped motion model
# reads well; from a moving vehicle it does not yet, docs/results.md), 640x360 at 30 fps --
# with its simulated ECCC station file. Reproduce it with
#   windcam sim --config examples/sim_phase2_example.yaml --out /tmp/example
# and copy videos/*.mp4 and station/en_climate_hourly_*.csv into examples/phase2/.
# Its seed and days (autumn 2025) are outside every training campaign.
preset: phase2
days: 1
minutes: 0.5
seed: 77
width: 640
height: 360
fps: 30
start_date: 2025-09-01
end_date: 2025-11-30
vehicle_speed_mps: 0
