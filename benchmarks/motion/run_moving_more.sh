#!/usr/bin/env bash
# The moving-camera twin on three times the drives (experiment, docs/results.md "The
# vehicle"): run_moving.sh's OUT_DIR (its tripod sessions and 2022 drives) plus the drives
# of sim_vehicle_2021.yaml and sim_vehicle_2020.yaml, cut by crown_tracks.py, built with
# dataset_moving_more.yaml, trained with train_moving.yaml into OUT_DIR/more/.
#   bash benchmarks/motion/run_moving_more.sh OUT_DIR   (after run_moving.sh OUT_DIR; ~1.5 h on 2 cores)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$(cd "${1:?usage: run_moving_more.sh OUT_DIR (of run_moving.sh)}" && pwd)"
windcam="${WINDCAM:-windcam}"
py="${PYTHON:-python}"
[ -f "$out/tracks/.done" ] || { echo "run_moving_more.sh: run run_moving.sh $out first" >&2; exit 2; }
for year in 2021 2020; do
  [ -f "$out/simv$year/floor.json" ] || "$windcam" sim -c "$here/sim_vehicle_$year.yaml" --out "$out/simv$year" --overwrite
  [ -f "$out/tracks$year/.done" ] || { "$py" "$here/crown_tracks.py" "$out/simv$year" "$out/tracks$year" \
    && touch "$out/tracks$year/.done"; }
done
mkdir -p "$out/more"
sed -e "s|@SIM@|$out/sim|g" -e "s|@SIMV@|$out/simv|g" -e "s|@CROWNS@|$out/tracks|g" \
    -e "s|@SIMV21@|$out/simv2021|g" -e "s|@CROWNS21@|$out/tracks2021|g" \
    -e "s|@SIMV20@|$out/simv2020|g" -e "s|@CROWNS20@|$out/tracks2020|g" \
    "$here/dataset_moving_more.yaml" > "$out/more/dataset.yaml"
WINDCAM="$windcam" bash "$here/train_eval.sh" "$out/more" "$here/train_moving.yaml"
