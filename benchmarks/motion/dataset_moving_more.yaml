# dataset_moving.yaml with three times the drives (experiment, 2026-12-18; docs/results.md,
# "The vehicle"): the crowns of sim_vehicle.yaml (2022), sim_vehicle_2021.yaml and
# sim_vehicle_2020.yaml, cut by crown_tracks.py, beside the same tripod sessions. The split
# is given in days so that the tripod days fall as in dataset_moving.yaml (150 train, 60
# val, 90 test) and every one of the 360 drive days trains (as proportions, the val and
# test shares would take 236 days, all of them tripod days, and leave 64 tripod days to
# train instead of 150).
videos: ["@SIM@/videos/*.mp4", "@CROWNS@/*.mp4", "@CROWNS21@/*.mp4", "@CROWNS20@/*.mp4"]
station: ["@SIM@/station/en_climate_hourly_*.csv", "@SIMV@/station/en_climate_hourly_*.csv",
          "@SIMV21@/station/en_climate_hourly_*.csv", "@SIMV20@/station/en_climate_hourly_*.csv"]
clip: {out_size: 112}
flow: true
flow_params: {max_step_px: 2.0}
blur_threshold: 0
occlusion_frac: 1.0
split: [510, 60, 90]
