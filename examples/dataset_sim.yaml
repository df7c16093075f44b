# The dataset of the small simulated campaign; paths are relative to this file, so it works
# as shipped after `windcam sim --config examples/sim_small.yaml --out examples/quickstart/sim`.
videos: [quickstart/sim/videos/*.mp4]
station: [quickstart/sim/station/en_climate_hourly_*.csv]
clip:
  clip_s: 2.7
  stride_s: 1.0
  n_frames: 20
split: [9, 2, 3]
