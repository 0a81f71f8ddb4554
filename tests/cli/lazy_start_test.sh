#!/usr/bin/env bash
# The tessera executable starts without the heavy libraries and opens its runtime module on the
# first call of a heavy builtin. usage: lazy_start_test.sh TESSERA
set -uo pipefail
tessera="$1"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# 1. None of the heavy libraries is a dependency of the executable itself.
needed=$(readelf -d "$tessera" | grep NEEDED)
for lib in OSMesa ode ipopt hdf5 opencv dnnl LLVM gomp; do
  if grep -qi "lib$lib" <<<"$needed"; then fail "tessera links lib$lib directly"; fi
done
count=$(ldd "$tessera" | wc -l)
if [ "$count" -gt 20 ]; then fail "tessera loads $count shared libraries at start (at most 20 expected)"; fi

# 2. Without the module beside it, the language, designs and the reference still work...
alone=$(mktemp -d)
trap 'rm -rf "$alone"' EXIT
cp "$tessera" "$alone/tessera"
out=$("$alone/tessera" -e 'space S {
  a: [x, y]
  b: [u, v]
}
print(len(full(S)))' 2>&1) || fail "a design script needed the module: $out"
[ "$out" = "4" ] || fail "a design script printed '$out', expected 4"
"$alone/tessera" docs | grep -q '`rollout(' || fail "docs without the module lacks rollout()"
# ...and a heavy builtin says what is missing, at the call.
err=$("$alone/tessera" -e 'print(1)
pick("o1")' 2>&1)
status=$?
[ $status -eq 1 ] || fail "a heavy call without the module exited $status, expected 1"
grep -q "<-e>:2:5: error: cannot load tessera's runtime module" <<<"$err" ||
  fail "a heavy call without the module said: $err"

# 3. With the module, a builtin taken as a value before the load forwards to the real one.
out=$("$tessera" -e 'let p = pick
print(place("o1", "bin"))
print(p("o1"))' 2>&1) || fail "heavy builtins after the load failed: $out"
[ "$out" = $'place(o1, bin)\npick(o1)' ] || fail "heavy builtins printed: $out"

if [ $failures -gt 0 ]; then exit 1; fi
echo "ok"
