# The clips of a moving-camera motion-cnn (an experiment for windcam estimate
# --moving-model, docs/models.md): only crowns seen from a vehicle, cut by crown_videos.py
# along windcam estimate's moving-camera window from two simulated drive campaigns
# (sim_vehicle_2021.yaml, sim_vehicle.yaml; 240 drives on different days), so its validation
# and test days are drives too. Same clip recipe as dataset.yaml; no occlusion filter (a
# background sweeping behind a crown changes most pixels, and windcam estimate feeds every
# tracked crown unfiltered).
videos: ["@CROWNS@/*.mp4", "@CROWNS2@/*.mp4"]
station: ["@SIMV@/station/en_climate_hourly_*.csv", "@SIMV2@/station/en_climate_hourly_*.csv"]
clip: {out_size: 112}
flow: true
blur_threshold: 0
occlusion_frac: 1.0
