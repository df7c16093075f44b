#!/usr/bin/env bash
# The shipped default reader, motion-gbm (docs/models.md, issue #43): a gradient-boosted
# reader of crown motion statistics, trained on eight fixed-camera campaigns of 24 days
# (sim_gbm_*.yaml: day means 1.5-45 and 45-100 km/h, the default look and 60 % cheap cameras,
# and one of palms and spruces): every crown in the simulator's boxes at two frame scales plus
# noisy stills, and every crown as windcam estimate finds and cuts it; storm rows weighed 0.2
# (the prior). Then its 90 % interval is calibrated on a campaign of its own
# (sim_gbm_calibration.yaml).
#   bash benchmarks/motion/run_gbm.sh OUT_DIR   (~1 h on 2 cores, no GPU)
# Resumable: every campaign, feature table and fit already in OUT_DIR is kept.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$(mkdir -p "${1:?usage: run_gbm.sh OUT_DIR}" && cd "$1" && pwd)"
windcam="${WINDCAM:-windcam}"
py="${PYTHON:-python}"
mkdir -p "$out/features"
seed=0
names="ordinary_a ordinary_b storm cheap cheap_storm palms ordinary_c cheap_b"
for name in $names; do
  seed=$((seed + 1))
  [ -f "$out/sim_$name/floor.json" ] || "$windcam" sim -c "$here/sim_gbm_$name.yaml" --out "$out/sim_$name" --overwrite
  # the simulator's own crown boxes at two frame scales, with noisy stills (truth 0 km/h)
  if [ ! -f "$out/features/$name.csv" ]; then
    "$py" "$here/gbm_reader.py" features "$out/sim_$name" --out "$out/features/$name.part.csv" \
      --scales 1,0.6 --stills 0.2 --seed "$seed"
    mv "$out/features/$name.part.csv" "$out/features/$name.csv"
  fi
  # the crowns as windcam estimate finds and cuts them (shipped detector, crown map)
  if [ ! -f "$out/features/$name.estimate.csv" ]; then
    "$py" "$here/gbm_reader.py" crowns "$out/sim_$name" --out "$out/features/$name.estimate.part.csv"
    mv "$out/features/$name.estimate.part.csv" "$out/features/$name.estimate.csv"
  fi
done
[ -f "$out/motion-gbm.safetensors" ] || "$py" "$here/gbm_reader.py" fit "$out"/features/*.csv \
  --label-max-kmh 100 --storm-weight 0.2 --out "$out/fit" --save "$out/motion-gbm.safetensors"
[ -f "$out/sim_calibration/floor.json" ] || "$windcam" sim -c "$here/sim_gbm_calibration.yaml" \
  --out "$out/sim_calibration" --overwrite
"$py" "$here/../estimate/reader.py" "calibration=$out/sim_calibration" --model "$out/motion-gbm.safetensors" \
  --calibrate 0.9 --out "$out/calibration"
echo "reader in $out/motion-gbm.safetensors; copy it to src/windcam/assets/motion/motion-gbm.safetensors"
