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
