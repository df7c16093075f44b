# The CPU-sized Phase-1 campaign of docs/results.md: as in the seed's Phase 1, one broadleaf
# tree seen from one tripod spot (same_tree), bare to full leaf; 150 short sessions on
# different days so that the test split holds many independent days; the default look
# randomisation (light, frame rate, encoder, camera shake, ground) per session.
preset: phase1
days: 150
minutes: 0.4
seed: 7
width: 480
height: 360
species: [broadleaf]
same_tree: true
leaf_density_range: [0.0, 1.0]
day_mean_range_kmh: [2, 45]
randomize:
  crown_px: [250, 320]
