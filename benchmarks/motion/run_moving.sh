#!/usr/bin/env bash
# The moving-camera motion-cnn (docs/models.md): the tripod campaign of run.sh plus a
# simulated drive (sim_vehicle.yaml) whose crowns crown_videos.py cuts along the estimate's
# moving-camera window; one motion-cnn trained on both, exported and evaluated on the test days.
#   bash benchmarks/motion/run_moving.sh OUT_DIR      (~1.5 h on 2 cores; steps already done are skipped)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$(mkdir -p "${1:?usage: run_moving.sh OUT_DIR}" && cd "$1" && pwd)"
windcam="${WINDCAM:-windcam}"
py="${PYTHON:-python}"
[ -f "$out/sim/floor.json" ] || "$windcam" sim -c "$here/sim.yaml" --out "$out/sim" --overwrite
[ -f "$out/simv/floor.json" ] || "$windcam" sim -c "$here/sim_vehicle.yaml" --out "$out/simv" --overwrite
[ -f "$out/crowns/.done" ] || { "$py" "$here/crown_videos.py" "$out/simv" "$out/crowns" && touch "$out/crowns/.done"; }
sed -e "s|@SIM@|$out/sim|g" -e "s|@SIMV@|$out/simv|g" -e "s|@CROWNS@|$out/crowns|g" \
  "$here/dataset_moving.yaml" > "$out/dataset.yaml"
bash "$here/train_eval.sh" "$out"
