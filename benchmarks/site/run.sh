#!/usr/bin/env bash
# "Your own site" (issue #31, docs/results.md) on a simulated new site: the shipped default
# as is, calibrated on the 10 fit days (isotonic, and a scale), and fine-tuned on them, each scored
# on the 15 test days.
#   bash benchmarks/site/run.sh OUT_DIR      (~10 min on 2 cores; steps already done are skipped)
# The commands are the README's "Your own site", with the days split chronologically.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$(mkdir -p "${1:?usage: run.sh OUT_DIR}" && cd "$1" && pwd)"
windcam="${WINDCAM:-windcam}"
sim="$out/sim"
[ -f "$sim/floor.json" ] || "$windcam" sim -c "$here/sim.yaml" --out "$sim" --overwrite
# the videos are named by their UTC start (YYYYMMDDTHHMMSSZ.mp4): the recording days, chronological
mapfile -t days < <(ls "$sim"/videos/ | cut -c1-8 | sort -u)
of_days() { for d in "$@"; do ls "$sim"/videos/"$d"T*.mp4; done; }
mapfile -t fit < <(of_days "${days[@]:0:10}")
mapfile -t val < <(of_days "${days[@]:10:5}")
mapfile -t test < <(of_days "${days[@]:15}")
station=(); for f in "$sim"/station/en_climate_hourly_*.csv; do station+=(--station "$f"); done
estimate() {  # estimate OUT VIDEO... [options]: skipped when done
  local dest="$1"; shift
  [ -f "$dest/.done" ] || { "$windcam" estimate "$@" --out "$dest" --no-video "${station[@]}" && touch "$dest/.done"; }
}
# 1. the shipped default as is (fit days: the calibration's readings; test days: its score)
estimate "$out/shipped" "${fit[@]}" "${test[@]}"
# 2. calibrate on the fit days, scored on the test days (the only other days of those runs)
"$windcam" calibrate "$out"/shipped/*/ --out "$out/cal.json" --fit-days 10 "${station[@]}"
estimate "$out/calibrated" "${test[@]}" --calibration "$out/cal.json"
# 2b. the one-number calibration (station = k x reading), for few fit days
"$windcam" calibrate "$out"/shipped/*/ --out "$out/cal_scale.json" --fit-days 10 --kind scale "${station[@]}"
estimate "$out/scaled" "${test[@]}" --calibration "$out/cal_scale.json"
# 3. fine-tune on the per-tree clips of the fit days (validation: the next 5 days)
printf -v list '"%s", ' "${fit[@]}" "${val[@]}"
sed -e "s|@VIDEOS@|[${list%, }]|" -e "s|@SIM@|$sim|" "$here/dataset.yaml" > "$out/dataset.yaml"
[ -f "$out/dataset/clips_metadata.csv" ] || "$windcam" dataset build "$out/dataset.yaml" --out "$out/dataset"
sed -e "s|@DATASET@|$out/dataset|" "$here/train.yaml" > "$out/train.yaml"
[ -f "$out/run/best.safetensors" ] || "$windcam" train "$out/train.yaml" --out "$out/run"
estimate "$out/finetuned" "${test[@]}" --model "$out/run/best.safetensors"
python "$here/summarise.py" "$out"
