# The per-tree clips of the moving-camera motion-cnn: the tripod crowns of dataset.yaml plus
# the crowns of simulated drives, cut by crown_videos.py along the estimate's moving-camera
# window. Same clip recipe as dataset.yaml; no occlusion filter either (a background
# sweeping behind a crown changes most pixels, and windcam estimate feeds every tracked
# crown unfiltered).
videos: ["@SIM@/videos/*.mp4", "@CROWNS@/*.mp4"]
station: ["@SIM@/station/en_climate_hourly_*.csv", "@SIMV@/station/en_climate_hourly_*.csv"]
clip: {out_size: 112}
flow: true
blur_threshold: 0
occlusion_frac: 1.0
