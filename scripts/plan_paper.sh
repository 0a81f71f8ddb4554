#!/usr/bin/env bash
# `tessera plan` of the three question scripts at paper scale (docs/results/plan/), each with
# rates from its own calibration on this machine (`plan --calibrate`: the first two calls of each
# stage builtin run once, shrunk). Minutes on 2 cores.
# usage: scripts/plan_paper.sh BUILD_DIR OUT_DIR   (writes OUT_DIR/q1.txt, q2.txt, q3.txt)
set -euo pipefail
cd "$(dirname "$0")/.."
tessera="$(cd "$1" && pwd)/tessera"
out="$2"
mkdir -p "$out"
for q in q1:q1_budget q2:q2_finetune q3:q3_dependent; do
  "$tessera" plan "scripts/${q#*:}.tess" --set scale=paper --out "$out/${q%%:*}" --calibrate \
    --cores 2 --cores 64 --cores 512 > "$out/${q%%:*}.txt"
done
