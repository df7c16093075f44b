# windcam dataset build examples/dataset.yaml --out my_dataset/
# Paths are relative to this file. Every field and its default: docs/dataset.md.
videos:
  - footage/*.mp4                  # names carry the UTC start, e.g. 20240501T093512Z.mp4
station:
  - eccc/en_climate_hourly_*_P1H.csv   # ECCC bulk hourly CSV (any variant), GeoMet, SWOB or plain CSV
# lst_offset_h: -5                 # only for station files without coordinates
# name_pattern: "cam1_%Y-%m-%d_%H-%M-%S"   # if your names follow another pattern (UTC)
# start_times:                     # or give start times explicitly
#   tree_window.mp4: "2024-05-01T12:00:00Z"   # file name, or path relative to this file
clip:                              # the ClipSpec: every later stage (training, estimation) reuses it
  clip_s: 2.7                      # seconds per clip
  stride_s: 1.0                    # 1 s: overlapping (Phase 1); 2.7: disjoint segments (Phase 2)
  n_frames: 20                     # equally spaced frames per clip
  crop_xyxy: null                  # [x1, y1, x2, y2] in source pixels, inside the frame; default: centred box
  crop_size: [1280, 720]           # size of that default centred box
  out_size: 224                    # greyscale, bilinear
blur_threshold: 80                 # Laplacian variance of the first frame below this -> dropped
occlusion_delta: 20                # grey levels
occlusion_frac: 0.4                # share of pixels changing between consecutive sampled frames
bins_kmh: [5, 10, 15, 20, 25, 30, 35]
split: [9, 2, 3]                   # train/val/test recording days (or proportions)
