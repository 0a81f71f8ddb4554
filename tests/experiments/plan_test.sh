#!/usr/bin/env bash
# `tessera plan` runs nothing costly: on a fresh --out it makes no cache entry and lists every
# stage as planned; after the script has run, every stage is cached and none is planned. With
# --calibrate it runs each stage call shrunk into <out>/calibration, keeps a rate for each, and
# the plan then has a cost for every stage. Camera trainings (CAMERA_SCRIPT) are rated apart from
# state ones: in an --out that has made only state trainings, a frozen encoder's takes their rate
# and an end-to-end one has none; the camera trainings of one dataset share one pretraining.
# usage: plan_test.sh TESSERA SCRIPT CAMERA_SCRIPT
set -euo pipefail
tessera="$1"
script="$2"
camera="$3"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

"$tessera" plan "$script" --out "$work/out" --cores 2 > "$work/plan.txt" 2> /dev/null
[ -z "$(ls "$work/out/cache" 2> /dev/null)" ] || { echo "FAIL: plan made cache entries"; ls "$work/out/cache"; exit 1; }
grep -Eq "^demos +1 +0 " "$work/plan.txt" && grep -Eq "^train +2 +0 " "$work/plan.txt" &&
  grep -Eq "^evaluate +1 +0 " "$work/plan.txt" || { echo "FAIL: the plan does not list the stages"; cat "$work/plan.txt"; exit 1; }

"$tessera" run "$script" --out "$work/out" > /dev/null
"$tessera" plan "$script" --out "$work/out" > "$work/cached.txt" 2> /dev/null
grep -Eq "^train +0 +2 " "$work/cached.txt" && ! grep -q "^  #" "$work/cached.txt" ||
  { echo "FAIL: after the run the plan does not find every stage cached"; cat "$work/cached.txt"; exit 1; }

"$tessera" plan "$camera" --out "$work/out" > "$work/camera.txt" 2> /dev/null
grep -Eq "^train_rgb +1 +0 +100 steps +[0-9.]+ (s|min|h)$" "$work/camera.txt" &&
  grep -Eq "^train_e2e +1 +0 +100 steps +no rate$" "$work/camera.txt" ||
  { echo "FAIL: camera trainings are not rated apart from state ones"; cat "$work/camera.txt"; exit 1; }
# The two trainings share one pretraining, whether their dataset is planned or made already.
"$tessera" run "$camera" --set data_only=true --out "$work/out" > /dev/null
"$tessera" plan "$camera" --out "$work/out" > "$work/camera_data.txt" 2> /dev/null
for plan in camera camera_data; do
  grep -Eq "^pretrain +1 +0 +8000 steps" "$work/$plan.txt" && grep -Eq "^train_rgb +1 +0 " "$work/$plan.txt" ||
    { echo "FAIL: $plan: the trainings do not share one planned pretraining"; cat "$work/$plan.txt"; exit 1; }
done
grep -Eq "^demos +0 +1 " "$work/camera_data.txt" ||
  { echo "FAIL: the camera dataset is not cached"; cat "$work/camera_data.txt"; exit 1; }

"$tessera" plan "$script" --out "$work/fresh" --calibrate --cores 2 > "$work/calibrated.txt" 2> /dev/null
[ "$(tail -n +2 "$work/fresh/calibration/rates.csv" | cut -d, -f1 | sort -u | wc -l)" = 4 ] ||
  { echo "FAIL: the calibration did not rate each of the 4 calls"; cat "$work/fresh/calibration/rates.csv"; exit 1; }
if grep -q "no rate" "$work/calibrated.txt"; then echo "FAIL: a stage has no rate after calibrating"; cat "$work/calibrated.txt"; exit 1; fi
[ -z "$(ls "$work/fresh/cache" 2> /dev/null)" ] || { echo "FAIL: calibrating made cache entries outside calibration/"; exit 1; }
echo "PASS"
