#!/usr/bin/env bash
# The README's main job: set up (missing Debian packages, release build), then run the
# offline compensation of the bundled reaching-motion signal at 100 ms with every predictor side
# by side, writing the compensated CSV to out/.
set -euo pipefail
cd "$(dirname "$0")/../.."
bash .ci/setup
mkdir -p out
build/apps/compensate/phaselead-compensate -i scenarios/data/reaching_60s.csv -o out/compensated_100ms.csv \
  --delay-ms 100 --compare
