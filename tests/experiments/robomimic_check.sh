#!/usr/bin/env bash
# A dataset made by `demos` opens the way robomimic reads it (Debian's h5py, /usr/bin/python3).
# usage: robomimic_check.sh TESSERA SOURCE_DIR
set -euo pipefail
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
path="$("$1" run "$2/tests/experiments/planned_dataset.tess" --out "$work")"
/usr/bin/python3 "$2/tests/runtime/data/robomimic_layout_check.py" "$path"
