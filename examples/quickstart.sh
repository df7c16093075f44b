#!/usr/bin/env bash
# End to end on synthetic data, about two minutes on a 2-core machine:
# simulate 14 short recording days, then build the labelled dataset from them.
#   bash examples/quickstart.sh            (after the README's first command)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
windcam="${WINDCAM:-$here/../.venv/bin/windcam}"
"$windcam" sim --config "$here/sim_small.yaml" --out "$here/quickstart/sim" --preview "$here/quickstart/preview.png"
"$windcam" dataset build "$here/dataset_sim.yaml" --out "$here/quickstart/dataset"
echo "dataset in $here/quickstart/dataset (see build.log); preview: $here/quickstart/preview.png"
