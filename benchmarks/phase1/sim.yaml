# The CPU-sized Phase-1 campaign of docs/results.md: as in the seed's Phase 1, one broadleaf
# tree seen from one tripod spot (same_tree), bare to full leaf; 600 short (12 s) sessions
# on different days over 26 months, so that the splits hold many independent days (an
# earlier 150 x 24 s campaign let the classifier memorise its ~100 training days); the
# default look randomisation (light, frame rate, encoder, camera shake, ground) per session.
preset: phase1
days: 600
minutes: 0.2
seed: 7
start_date: 2023-01-15
end_date: 2025-02-28
width: 480
height: 360
species: [broadleaf]
same_tree: true
leaf_density_range: [0.0, 1.0]
day_mean_range_kmh: [2, 45]
randomize:
  crown_px: [250, 320]
