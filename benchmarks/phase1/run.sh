#!/usr/bin/env bash
# The CPU-sized Phase-1 benchmark of docs/results.md: simulate, build, train (classifier and
# regressor, Table 4.4 recipe), evaluate on the test days with the label-noise floor.
#   bash benchmarks/phase1/run.sh OUT_DIR        (~2 h on 2 cores; every step resumes)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$(mkdir -p "${1:?usage: run.sh OUT_DIR}" && cd "$1" && pwd)"
wc="${WINDCAM:-windcam}"
[ -f "$out/sim/floor.json" ] || $wc sim --config "$here/sim.yaml" --out "$out/sim"
cat > "$out/dataset.yaml" <<YAML
videos: ["sim/videos/*.mp4"]
station: ["sim/station/en_climate_hourly_*.csv"]
clip: {out_size: 112}
YAML
[ -f "$out/ds/clips_metadata.csv" ] || $wc dataset build "$out/dataset.yaml" --out "$out/ds" --resume
for task in classification regression; do
  sed "s|@DATASET@|$out/ds|" "$here/train.yaml" | sed "s|@TASK@|$task|" > "$out/train_$task.yaml"
done
# the two runs in parallel, one thread each (2 cores)
for task in classification regression; do
  flag=""; [ -f "$out/runs/$task/last.safetensors" ] && flag="--resume"
  $wc train "$out/train_$task.yaml" --out "$out/runs/$task" $flag > "$out/train_$task.log" 2>&1 &
done
wait
for task in classification regression; do
  $wc evaluate "$out/runs/$task/best.safetensors" "$out/ds" --split test --sim "$out/sim" --out "$out/eval/$task"
done
