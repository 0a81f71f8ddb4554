#!/usr/bin/env python3
"""Mutated golden scripts through `tessera run`: each mutant twice, exit codes counted.

usage: tests/fuzz/mutated_scripts.py TESSERA [COUNT] [--seed N] [--timeout SECONDS]

Mutant i (0 <= i < COUNT, default 300) is golden script i mod N (in sorted order) with 1 to 4
edits drawn from Random(seed * 1000003 + i): a deleted, duplicated or swapped span, a swapped
line, an inserted token, a changed byte, an extreme number or a truncation. The same seed gives
the same mutants. Each runs in a copy of tests/golden beside its original (so its imports
resolve), with a fresh --out, twice. A signal (exit above 128), a timeout, or two runs of one
mutant that disagree is a failure: it is kept under build-mutants/ and the script exits 1.
"""
import argparse
import collections
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile

TOKENS = ["(", ")", "[", "]", "{", "}", ",", ":", ";", "=", "==", "!=", "=>", "..", ".", '"', "\\", "#",
          "-", "+", "*", "/", "%", "<", ">=", " in ", " and ", " not ", "nil", "true", "nan", "inf", "0",
          "-1", "1e308", "9223372036854775807", "-9223372036854775808", "0.0", '"\u00e9"', '"${x}"',
          "let ", "var ", "fn ", "for ", "while false ", "return ", "break", "import ", "space ",
          "require ", "\n", " ", "\t", "\u0000", "\xff", "x", "[[[[[[", "]]]]]]"]
NUMBER = re.compile(r"\b\d+(\.\d+)?\b")


def mutate(text, rng):
    for _ in range(rng.randint(1, 4)):
        n = len(text)
        op = rng.randrange(8)
        i = rng.randrange(n + 1)
        j = min(n, i + rng.randint(1, 20))
        if op == 0:  # delete a span
            text = text[:i] + text[j:]
        elif op == 1:  # duplicate a span elsewhere
            k = rng.randrange(n + 1)
            text = text[:k] + text[i:j] + text[k:]
        elif op == 2:  # insert a token
            text = text[:i] + rng.choice(TOKENS) + text[i:]
        elif op == 3 and n:  # change a byte
            i = min(i, n - 1)
            text = text[:i] + chr(rng.randrange(32, 127)) + text[i + 1:]
        elif op == 4:  # swap two lines
            lines = text.split("\n")
            a, b = rng.randrange(len(lines)), rng.randrange(len(lines))
            lines[a], lines[b] = lines[b], lines[a]
            text = "\n".join(lines)
        elif op == 5:  # an extreme number in place of one
            numbers = list(NUMBER.finditer(text))
            if numbers:
                m = rng.choice(numbers)
                text = text[:m.start()] + rng.choice(["0", "-1", "100000000", "1e308", "9223372036854775807"]) + text[m.end():]
        elif op == 6:  # swap two spans
            k = rng.randrange(n + 1)
            l = min(n, k + rng.randint(1, 20))
            if j <= k:
                text = text[:i] + text[k:l] + text[j:k] + text[i:j] + text[l:]
        else:  # truncate
            text = text[:i]
    return text


def args_of(text):
    for line in text.split("\n"):
        if not line.startswith("#"):
            break
        if line.startswith("# args:"):
            return line[7:].split()
    return []


def main():
    p = argparse.ArgumentParser()
    p.add_argument("tessera")
    p.add_argument("count", type=int, nargs="?", default=300)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--timeout", type=float, default=30)
    o = p.parse_args()
    tessera = os.path.abspath(o.tessera)
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
    golden = os.path.join(root, "tests", "golden")
    cases = sorted(os.path.relpath(os.path.join(d, f), golden) for d, _, fs in os.walk(golden) for f in fs
                   if f.endswith(".tess") and os.path.basename(d) != "lib")
    work = tempfile.mkdtemp(prefix="tessera-mutants-")
    copy = os.path.join(work, "golden")
    shutil.copytree(golden, copy)
    kept = os.path.join(root, "build-mutants")
    codes = [collections.Counter(), collections.Counter()]
    failures = []
    disagree = 0
    try:
        for i in range(o.count):
            case = cases[i % len(cases)]
            source = open(os.path.join(golden, case), encoding="utf-8").read()
            mutant = mutate(source, random.Random(o.seed * 1000003 + i))
            folder = os.path.dirname(os.path.join(copy, case))
            name = ".mutant-%d.tess" % i
            with open(os.path.join(folder, name), "w", encoding="utf-8", errors="surrogateescape") as f:
                f.write(mutant)
            seen = []
            for run in range(2):
                out = os.path.join(work, "out")
                shutil.rmtree(out, ignore_errors=True)
                try:
                    r = subprocess.run([tessera, "run", name, "--out", out] + args_of(source), cwd=folder,
                                       stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                       timeout=o.timeout)
                    code = r.returncode if r.returncode >= 0 else 128 - r.returncode  # -N: killed by signal N
                except subprocess.TimeoutExpired:
                    code = "timeout"
                codes[run][code] += 1
                seen.append(code)
            bad = [c for c in seen if c == "timeout" or c > 128]
            disagree += seen[0] != seen[1]
            if bad or seen[0] != seen[1]:
                os.makedirs(kept, exist_ok=True)
                shutil.copy(os.path.join(folder, name), os.path.join(kept, "mutant-%d-%s" % (i, case.replace("/", "_"))))
                failures.append("mutant %d of %s: exits %s" % (i, case, seen))
            os.remove(os.path.join(folder, name))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    for run in range(2):
        counts = ", ".join("exit %s: %d" % (c, n) for c, n in sorted(codes[run].items(), key=lambda kv: str(kv[0])))
        print("run %d: %d mutants (seed %d, %d golden scripts): %s" % (run + 1, o.count, o.seed, len(cases), counts))
    signals = sum(n for c in codes for k, n in c.items() if k != "timeout" and k > 128)
    timeouts = sum(c["timeout"] for c in codes)
    print("signals: %d, timeouts: %d, mutants whose two runs disagree: %d" % (signals, timeouts, disagree))
    for f in failures:
        print("FAIL " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
