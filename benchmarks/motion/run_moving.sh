#!/usr/bin/env bash
# The moving-camera motion-cnn (docs/models.md): the tripod campaign of run.sh plus a
# simulated drive (sim_vehicle.yaml) whose crowns are cut into per-tree pieces; one
# motion-cnn trained on both (dataset_moving.yaml), exported and evaluated on the test days.
# Use it with `windcam estimate --moving-model OUT_DIR/run/best.onnx`. The drive crowns are
# cut by crown_tracks.py along detected tracks, as windcam estimate meets them.
#   bash benchmarks/motion/run_moving.sh OUT_DIR   (~1.7 h on 2 cores; steps done are skipped)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$(mkdir -p "${1:?usage: run_moving.sh OUT_DIR}" && cd "$1" && pwd)"
pieces="$out/tracks"
windcam="${WINDCAM:-windcam}"
py="${PYTHON:-python}"
[ -f "$out/sim/floor.json" ] || "$windcam" sim -c "$here/sim.yaml" --out "$out/sim" --overwrite
[ -f "$out/simv/floor.json" ] || "$windcam" sim -c "$here/sim_vehicle.yaml" --out "$out/simv" --overwrite
[ -f "$pieces/.done" ] || { "$py" "$here/crown_tracks.py" "$out/simv" "$pieces" && touch "$pieces/.done"; }
sed -e "s|@SIM@|$out/sim|g" -e "s|@SIMV@|$out/simv|g" -e "s|@CROWNS@|$pieces|g" \
  "$here/dataset_moving.yaml" > "$out/dataset.yaml"
bash "$here/train_eval.sh" "$out" "$here/train_moving.yaml"
