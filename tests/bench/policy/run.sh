#!/bin/sh
# Prints the policy benchmark: tessera and the PyTorch reference of the identical network, on 1
# and 2 threads, with ratios and the fraction of GEMM peak. Builds nothing.
# This machine's speed drifts by up to 30% from minute to minute (other virtual machines share
# the host), so the two programs alternate for several rounds and each figure is the best round
# (the least disturbed one); the median round is shown beside it.
# Usage: tests/bench/policy/run.sh <build dir> [rounds, default 3]
set -e
build="${1:?usage: run.sh <build dir> [rounds]}"
rounds="${2:-3}"
here="$(cd "$(dirname "$0")" && pwd)"
bench="$build/tests/bench/policy/policy_bench"
gemm="$build/tests/bench/policy/policy_gemm_bench"
for program in "$bench" "$gemm"; do
  [ -x "$program" ] || { echo "run.sh: $program not built (cmake --build $build --target $(basename "$program"))" >&2; exit 1; }
done
load="$(cut -d' ' -f1-3 /proc/loadavg)"
out="$(mktemp)"
trap 'rm -f "$out"' EXIT
for round in $(seq "$rounds"); do
  for threads in 1 2; do
    # Both programs on the same cores: the two cores of this machine differ by up to 10%.
    cores="$(seq -s, 0 $((threads - 1)))"
    pin="taskset -c $cores"
    OMP_NUM_THREADS=$threads $pin "$bench" $threads | sed 's/^/tessera /' >>"$out"
    OMP_NUM_THREADS=$threads $pin "$gemm" $threads | sed 's/^/gemm /' >>"$out"
    # PyTorch's best configuration here (DEPENDENCIES.md): the OpenMP OpenBLAS, with the variables
    # that force AVX2 kernels unset for this command only.
    if /usr/bin/python3 -c "import torch" 2>/dev/null; then
      env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OMP_NUM_THREADS=$threads \
        $pin /usr/bin/python3 "$here/torch_bench.py" $threads | sed 's/^/pytorch /' >>"$out"
    else
      echo "pytorch # not available: /usr/bin/python3 cannot import torch" >>"$out"
    fi
  done
done
grep '#' "$out" | sed 's/^[a-z]* # /# /' | sort -u
blas="$(update-alternatives --query libblas.so.3-x86_64-linux-gnu 2>/dev/null | awk '/^Value:/ {print $2}')"
echo "# pytorch BLAS: ${blas:-unknown}, OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE unset"
echo "# load average before the run: $load; $rounds rounds"
awk -v rounds="$rounds" '
  $2 == "#" { next }
  # GEMM figures: the best of every round.
  $1 == "gemm" && $2 == "peak" { if ($4 + 0 > peaks[$3] + 0) peaks[$3] = $4; next }
  $1 == "gemm" && $2 == "shape" {
    g = $3 " " $4 " " $5 " " $6
    if (!(g in eigen)) shapes[++nshapes] = g
    if ($7 + 0 > eigen[g] + 0) eigen[g] = $7
    if ($8 + 0 > onednn[g] + 0) onednn[g] = $8
    next
  }
  {
    key = $2 " " $3 " " $4; keys[key] = 1; n = ++count[$1, key]
    wall[$1, key, n] = $5; gflops[$1, key, n] = $6; cpu[$1, key, n] = $7
  }
  # Best round: the most samples/s for training, the fewest ms for a chunk.
  function better(kind, a, b) { return kind == "train" ? a > b : a < b }
  function best(arr, who, key, kind,   i, b) {
    b = 0
    for (i = 1; i <= count[who, key]; ++i) if (b == 0 || better(kind, arr[who, key, i] + 0, arr[who, key, b] + 0)) b = i
    return b
  }
  function median(arr, who, key,   i, j, n, t, x) {
    n = count[who, key]
    if (n == 0) return ""
    for (i = 1; i <= n; ++i) x[i] = arr[who, key, i]
    for (i = 2; i <= n; ++i) for (j = i; j > 1 && x[j - 1] + 0 > x[j] + 0; --j) { t = x[j]; x[j] = x[j - 1]; x[j - 1] = t }
    return n % 2 ? x[(n + 1) / 2] : (x[n / 2] + x[n / 2 + 1]) / 2
  }
  function ratio(kind, t, p) {
    if (p == "" || t == "") return "-"
    return sprintf("%.2fx", kind == "train" ? t / p : p / t)
  }
  END {
    printf "%-6s %-5s %-7s | %10s %10s %7s %7s | %8s %8s | %10s %10s %7s\n", "figure", "batch", "threads", "tessera", "pytorch",
           "ratio", "median", "GFLOP/s", "of peak", "tess cpu", "torch cpu", "ratio"
    n = split("train 64 1,train 256 1,chunk 1 1,chunk 64 1,train 64 2,train 256 2,chunk 1 2,chunk 64 2", order, ",")
    for (i = 1; i <= n; ++i) {
      k = order[i]; split(k, f, " ")
      if (!(k in keys)) continue
      bt = best(wall, "tessera", k, f[1]); bp = best(wall, "pytorch", k, f[1])
      t = wall["tessera", k, bt]; p = bp ? wall["pytorch", k, bp] : ""; gf = gflops["tessera", k, bt]
      tc = cpu["tessera", k, best(cpu, "tessera", k, f[1])]; pc = bp ? cpu["pytorch", k, best(cpu, "pytorch", k, f[1])] : ""
      peak = peaks[f[3]]
      printf "%-6s %-5s %-7s | %10s %10s %7s %7s | %8.1f %7.0f%% | %10s %10s %7s\n", f[1], f[2], f[3], t, p, ratio(f[1], t, p),
             ratio(f[1], median(wall, "tessera", k), median(wall, "pytorch", k)), gf, 100 * gf / peak, tc, pc, ratio(f[1], tc, pc)
    }
    print "train in samples/s, chunk (16 actions, 10 Euler steps) in ms; ratio > 1 means tessera is faster."
    print "Each figure is the best of " rounds " rounds; median is the ratio of the two programs median rounds."
    printf "GFLOP/s and of peak are tessera wall-clock figures against the GEMM peak: oneDNN float GEMM of\n"
    printf "1024^3, one per thread, %.1f GFLOP/s on 1 thread and %.1f on 2 (best round).\n", peaks[1], peaks[2]
    print "cpu columns use process CPU time instead of wall-clock time, which other processes on the cores do not inflate."
    print ""
    print "The linear layers float GEMM on one thread, GFLOP/s (best round): Eigen product and oneDNN (tess::nn::gemm)."
    printf "%-14s %5s %5s %5s | %8s %8s %7s\n", "product", "m", "n", "k", "Eigen", "oneDNN", "ratio"
    for (i = 1; i <= nshapes; ++i) {
      split(shapes[i], f, " ")
      printf "%-14s %5s %5s %5s | %8.1f %8.1f %6.2fx\n", f[1], f[2], f[3], f[4], eigen[shapes[i]], onednn[shapes[i]],
             onednn[shapes[i]] / eigen[shapes[i]]
    }
  }' "$out"
