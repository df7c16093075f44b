#!/usr/bin/env bash
# Rebuild one shipped model from a clean checkout, install it under src/windcam/assets and
# record its provenance (benchmarks/provenance.py: commit, command, recipe, data digest, sha256).
#   bash benchmarks/rebuild.sh detector OUT_DIR   (~1.5 h on 2 cores)  tree-yolov8n.{pt,onnx}
#   bash benchmarks/rebuild.sh motion OUT_DIR     (~1 h)    motion-cnn-grey.{safetensors,onnx} (and the base motion-cnn)
#   bash benchmarks/rebuild.sh capture OUT_DIR    (~2 h)    motion-cnn.{safetensors,onnx}: the base, fine-tuned
#   bash benchmarks/rebuild.sh moving OUT_DIR     (~1.7 h)  motion-cnn-moving.{safetensors,onnx}
#   bash benchmarks/rebuild.sh gbm OUT_DIR        (~1 h)    motion-gbm.safetensors (the default reader)
# Steps already done in OUT_DIR are skipped.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
assets="$here/../src/windcam/assets"
name="${1:?usage: rebuild.sh detector|motion|capture|moving|gbm OUT_DIR}"
out="$(mkdir -p "${2:?usage: rebuild.sh detector|motion|capture|moving|gbm OUT_DIR}" && cd "$2" && pwd)"
py="${PYTHON:-python}"
case "$name" in
  detector)
    bash "$here/detector/run.sh" "$out"
    cp "$out/run/weights/best.pt" "$assets/detector/tree-yolov8n.pt"
    cp "$out/run/weights/best.onnx" "$assets/detector/tree-yolov8n.onnx" ;;
  motion)
    bash "$here/motion/run.sh" "$out"
    cp "$out/run_motion-cnn-grey/best.safetensors" "$assets/motion/motion-cnn-grey.safetensors"
    cp "$out/run_motion-cnn-grey/best.onnx" "$assets/motion/motion-cnn-grey.onnx" ;;
  capture)
    bash "$here/motion/run_capture.sh" "$out"
    cp "$out/run/best.safetensors" "$assets/motion/motion-cnn.safetensors"
    cp "$out/run/best.onnx" "$assets/motion/motion-cnn.onnx" ;;
  moving)
    bash "$here/motion/run_moving.sh" "$out"
    cp "$out/run/best.safetensors" "$assets/motion/motion-cnn-moving.safetensors"
    cp "$out/run/best.onnx" "$assets/motion/motion-cnn-moving.onnx" ;;
  gbm)
    bash "$here/motion/run_gbm.sh" "$out"
    cp "$out/motion-gbm.safetensors" "$assets/motion/motion-gbm.safetensors" ;;
  *) echo "rebuild.sh: the model is detector, motion, capture, moving or gbm, not '$name'" >&2; exit 2 ;;
esac
"$py" "$here/provenance.py" "$name" "$out"
