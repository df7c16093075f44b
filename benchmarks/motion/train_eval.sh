#!/usr/bin/env bash
# Build OUT_DIR/dataset.yaml into a dataset, train motion-cnn on it with train.yaml
# (resuming an interrupted run), export ONNX and evaluate on the test days; the last steps
# of run_moving.sh.
#   bash benchmarks/motion/train_eval.sh OUT_DIR [TRAIN_YAML]   (default: train.yaml here)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$(cd "${1:?usage: train_eval.sh OUT_DIR}" && pwd)"
windcam="${WINDCAM:-windcam}"
[ -f "$out/dataset/stats.json" ] || "$windcam" dataset build "$out/dataset.yaml" --out "$out/dataset"
sed -e "s|@DATASET@|$out/dataset|" "${2:-$here/train.yaml}" > "$out/train.yaml"
flag=""; [ -f "$out/run/last.safetensors" ] && flag="--resume"
[ -f "$out/run/best.onnx" ] || "$windcam" train "$out/train.yaml" --out "$out/run" $flag > "$out/train.log" 2>&1
"$windcam" export "$out/run/best.safetensors" --onnx
"$windcam" evaluate "$out/run/best.safetensors" "$out/dataset" --split test --out "$out/eval"
echo "model in $out/run/best.{safetensors,onnx}"
