#!/usr/bin/env bash
# The shipped tree detector (docs/models.md): simulate five training campaigns and one
# held-out campaign, merge them with close-ups, train YOLOv8n from its architecture (no
# weights), export ONNX, score it on the held-out campaign and on the real tree.
#   bash benchmarks/detector/run.sh OUT_DIR       (~1.5 h on 2 cores; steps already done are skipped)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$(mkdir -p "${1:?usage: run.sh OUT_DIR}" && cd "$1" && pwd)"
py="${PYTHON:-python}"
# A phase2 (all species) · B vehicle-turns · C phase1 (all species) · D phase1, larger crowns
# · E phase1, broad crowns filling the frame · U held out: phase2, another seed and year
# · V held out too (2026-12-22): a fresh seed and year, scored only
for n in A B C D E U V; do
  every=2.0; [ "$n" = B ] && every=1.0
  [ -f "$out/y_$n/data.yaml" ] || "$py" - "$here/sim_$n.yaml" "$out/s_$n" "$out/y_$n" "$every" <<'PY'
import sys
from windcam.config import load_config
from windcam.sim.config import SimConfig
from windcam.sim.run import run_sim
run_sim(load_config(sys.argv[1], SimConfig), sys.argv[2], export_yolo=sys.argv[3], yolo_every_s=float(sys.argv[4]),
        overwrite=True)
PY
  rm -rf "$out/s_$n/videos"
done
[ -f "$out/data/data.yaml" ] || "$py" "$here/prepare.py" "$out/data" "$out/y_A:0.5" "$out/y_B:0" "$out/y_C:1" \
  "$out/y_D:1" "$out/y_E:1"
[ -f "$out/run/weights/best.pt" ] || windcam detector train "$out/data/data.yaml" --out "$out/run" --imgsz 320 \
  --epochs 18 --threads 2 close_mosaic=5
windcam detector export "$out/run/weights/best.pt" --onnx
for n in U V; do
  printf 'test: [images/train, images/val, images/test]\nnames:\n  0: tree\n' > "$out/y_$n/heldout.yaml"
done
windcam detector eval "$out/run/weights/best.pt" "$out/y_V/heldout.yaml" --split test --out "$out/heldout_V.json"
for sz in 320 640; do
  windcam detector eval "$out/run/weights/best.pt" "$out/y_U/heldout.yaml" --split test --imgsz $sz \
    --out "$out/heldout_$sz.json"
done
windcam detector eval vegetation "$out/y_U/heldout.yaml" --split test --out "$out/heldout_vegetation.json"
