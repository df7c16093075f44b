phase1:
  preset: phase1
  backdrop: null
  days: 200
  minutes: 0.12
  seed: 41
  fps: null
  width: 480
  height: 360
  species:
  - broadleaf
  - conifer
  - slender
  - spruce
  - palm
  leaf_density_range:
  - 0.0
  - 1.0
  turbulence_intensity: 0.2
  tree_correlation: 0.7
  n_trees: null
  same_tree: false
  crop_sidecar: true
  start_date: '2023-01-01'
  end_date: '2024-12-31'
  day_mean_range_kmh:
  - 2.0
  - 50.0
  vogel_exponent: -0.7
  vehicle_speed_mps: null
  occluders_per_min: 0.5
  defocus_per_min: 0.5
  noise_sigma: null
  crf: null
  x264_preset: null
  deblock: true
  threads: 1
  station:
    climate_id: '7099999'
    name: WINDCAM SIM STATION
    province: 'ON'
    lat: 45.32
    lon: -75.67
    averaging_min: 10
    offset_range:
    - 0.1
    - 0.2
    turbulence_intensity: 0.15
    missing_hours_frac: 0.0
  randomize:
    enabled: true
    lighting:
      sunny: 0.35
      overcast: 0.45
      dusk: 0.2
    fps:
    - 24.0
    - 25.0
    - 30.0
    - 60.0
    crf:
    - 18
    - 30
    x264_presets:
    - ultrafast
    - superfast
    noise_sigma:
    - 0.5
    - 1.5
    crown_px:
    - 40.0
    - 400.0
    jitter_px:
    - 0.1
    - 1.0
    pans_per_min: 0.25
    pan_frac:
    - 0.01
    - 0.04
    pan_s:
    - 4.0
    - 12.0
    flicker:
    - 0.0
    - 0.003
    ae_steps_per_min: 0.5
    ae_step:
    - 0.03
    - 0.1
    ground:
      lawn: 0.25
      grass: 0.45
      crops: 0.3
    wave_px:
    - 2.0
    - 6.0
    cloud_speed:
    - 0.5
    - 2.0
  clip:
    clip_s: 2.7
    stride_s: 1.0
    n_frames: 20
    crop_xyxy: null
    crop_size:
    - 1280
    - 720
    out_size: 224
    crop_margin: 0.1
  split:
  - 9.0
  - 2.0
  - 3.0
phase1_data:
  clip:
    clip_s: 2.7
    stride_s: 1.0
    n_frames: 20
    crop_xyxy: null
    crop_size:
    - 1280
    - 720
    out_size: 112
    crop_margin: 0.1
  blur_threshold: 0.0
train:
  epoch_clips: 4000
  max_epochs_phase1: 25
  max_epochs_motion: 30
  threads: 2
  device: auto
grid:
  enabled: true
  pairs:
  - - 0.001
    - 16
  - - 0.001
    - 32
  - - 0.0001
    - 16
  - - 0.0001
    - 32
  - - 1.0e-05
    - 32
  max_epochs: 6
detector:
  start: default
  epochs: 8
  imgsz: 320
  frame_every_s: 4.0
phase2:
  sim:
    preset: phase2
    backdrop: null
    days: 24
    minutes: 0.5
    seed: 909
    fps: 30.0
    width: 640
    height: 360
    species: null
    leaf_density_range:
    - 0.0
    - 1.0
    turbulence_intensity: 0.2
    tree_correlation: 0.7
    n_trees: null
    same_tree: false
    crop_sidecar: false
    start_date: '2025-07-01'
    end_date: '2025-12-31'
    day_mean_range_kmh:
    - 1.5
    - 45.0
    vogel_exponent: -0.7
    vehicle_speed_mps: null
    occluders_per_min: 0.5
    defocus_per_min: 0.5
    noise_sigma: null
    crf: null
    x264_preset: null
    deblock: true
    threads: 1
    station:
      climate_id: '7099999'
      name: WINDCAM SIM STATION
      province: 'ON'
      lat: 45.32
      lon: -75.67
      averaging_min: 10
      offset_range:
      - 0.1
      - 0.2
      turbulence_intensity: 0.15
      missing_hours_frac: 0.0
    randomize:
      enabled: true
      lighting:
        sunny: 0.35
        overcast: 0.45
        dusk: 0.2
      fps:
      - 24.0
      - 25.0
      - 30.0
      - 60.0
      crf:
      - 18
      - 30
      x264_presets:
      - ultrafast
      - superfast
      noise_sigma:
      - 0.5
      - 1.5
      crown_px:
      - 40.0
      - 400.0
      jitter_px:
      - 0.1
      - 1.0
      pans_per_min: 0.25
      pan_frac:
      - 0.01
      - 0.04
      pan_s:
      - 4.0
      - 12.0
      flicker:
      - 0.0
      - 0.003
      ae_steps_per_min: 0.5
      ae_step:
      - 0.03
      - 0.1
      ground:
        lawn: 0.25
        grass: 0.45
        crops: 0.3
      wave_px:
      - 2.0
      - 6.0
      cloud_speed:
      - 0.5
      - 2.0
    clip:
      clip_s: 2.7
      stride_s: 1.0
      n_frames: 20
      crop_xyxy: null
      crop_size:
      - 1280
      - 720
      out_size: 224
      crop_margin: 0.1
    split:
    - 9.0
    - 2.0
    - 3.0
  vehicle_speed_mps: 6.0
  split:
  - 0.34
  - 0.33
  - 0.33
  estimate:
    keep_share: 0.75
    c_min: 0.4
    fusion: weighted
    camera: auto
    drift_frac: 0.15
    fit_order: 2
    detect_every: 1
    batch: 16
    threads: 2
    sort:
      max_age: 1
      min_hits: 3
      iou_threshold: 0.3
    detect:
      conf_threshold: 0.35
      iou_threshold: 0.5
      imgsz: null
      rect: true
      max_det: 300
      batch: 8
      threads: 2
      device: cpu
      vegetation:
        work_width: 320
        exg_min: 0.04
        texture_min: 6.0
        sky_colour_dist: 18.0
        ground_colour_dist: 18.0
        open_frac: 0.025
        close_frac: 0.02
        min_area_frac: 0.004
        split_min_dist_frac: 1.0
  c_min_sweep:
  - 0.3
  - 0.4
  - 0.5
  - 0.6
  - 0.7
n_boot: 2000
