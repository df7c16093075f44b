# windcam sim --config examples/sim_phase1.yaml --out sim/
# Every SimConfig field may appear here; command-line flags override these values.
preset: phase1
days: 14
minutes: 3
seed: 42
width: 1280
height: 720
species: [broadleaf]
leaf_density_range: [0.0, 1.0]   # bare on the first day, full leaf on the last
turbulence_intensity: 0.2
start_date: 2024-01-15
end_date: 2024-06-20
occluders_per_min: 0.5
defocus_per_min: 0.5
station:
  climate_id: "7099999"
  averaging_min: 10
  missing_hours_frac: 0.0
# Per-session look (docs/simulator.md, "Randomised per session"); fps, crf, x264_preset and
# noise_sigma set above this section would win over their ranges.
randomize:
  lighting: {sunny: 0.35, overcast: 0.45, dusk: 0.2}
  ground: {lawn: 0.25, grass: 0.45, crops: 0.3}
  fps: [24, 25, 30, 60]
  crf: [18, 30]
  crown_px: [40, 400]     # one tree per campaign, +-8 % per session
  jitter_px: [0.1, 1.0]   # camera shake std at 30 km/h
  pans_per_min: 0.25
