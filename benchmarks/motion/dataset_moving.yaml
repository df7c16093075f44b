# The per-tree clips of the moving-camera motion-cnn: the tripod crowns of dataset.yaml plus
# the crowns of simulated drives, cut by crown_tracks.py along the estimate's moving-camera
# window. Same clip recipe as dataset.yaml; no occlusion filter either (a background
# sweeping behind a crown changes most pixels, and windcam estimate feeds every tracked
# crown unfiltered).
videos: ["@SIM@/videos/*.mp4", "@CROWNS@/*.mp4"]
station: ["@SIM@/station/en_climate_hourly_*.csv", "@SIMV@/station/en_climate_hourly_*.csv"]
clip: {out_size: 112}
flow: true
# Content sweeping through the window faster than a crown sways (the background and the
# trees nearer or farther than the crown) is left out of each pixel's mean: 2 px per step
# at 112 px (windcam.features.flow, FlowParams.max_step_px; 2026-12-18).
flow_params: {max_step_px: 2.0}
blur_threshold: 0
occlusion_frac: 1.0
