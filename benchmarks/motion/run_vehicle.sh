#!/usr/bin/env bash
# A moving-camera motion-cnn trained on drive crowns only (docs/models.md, experiment): two
# simulated drive campaigns (sim_vehicle_2021.yaml, sim_vehicle.yaml; 240 drives), every
# tree cut by crown_videos.py along the estimate's moving-camera window, one dataset
# (dataset_vehicle.yaml: its val and test days are drives), trained, exported, evaluated.
# Use it with `windcam estimate --moving-model OUT_DIR/run/best.onnx`.
#   bash benchmarks/motion/run_vehicle.sh OUT_DIR      (~1.3 h on 2 cores; steps already done are skipped)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$(mkdir -p "${1:?usage: run_vehicle.sh OUT_DIR}" && cd "$1" && pwd)"
windcam="${WINDCAM:-windcam}"
py="${PYTHON:-python}"
for name in sim_vehicle_2021 sim_vehicle; do
  [ -f "$out/$name/floor.json" ] || "$windcam" sim -c "$here/$name.yaml" --out "$out/$name" --overwrite
  [ -f "$out/crowns_$name/.done" ] || { "$py" "$here/crown_videos.py" "$out/$name" "$out/crowns_$name" \
    && touch "$out/crowns_$name/.done"; }
done
sed -e "s|@CROWNS@|$out/crowns_sim_vehicle|" -e "s|@CROWNS2@|$out/crowns_sim_vehicle_2021|" \
    -e "s|@SIMV@|$out/sim_vehicle|" -e "s|@SIMV2@|$out/sim_vehicle_2021|" "$here/dataset_vehicle.yaml" > "$out/dataset.yaml"
bash "$here/train_eval.sh" "$out"
