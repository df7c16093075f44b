# The shipped example of windcam estimate (examples/phase2/): 30 s of a simulated phase2
# drive -- 8 crowns of mixed species seen from a vehicle at 6 m/s, 640x360 at 30 fps --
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
