#!/usr/bin/env python3
"""Differential test of random friction scenes: the exact solver against the located BDF.

Not part of ctest (a few minutes per 150 scenes, and the BDF's own limits give expected disagreements that
need a look, doc/testing.md). Each scene is a chain of 2-5 inertias whose elements have, at random,
friction, a lash, damping; a spring (with or without friction) to ground; a ramp from rest. Each runs
`clunk simulate --compare --events located` at --rtol; a scene whose events disagree is run again at
1e-12. Prints a JSON summary: exit codes, agreements, and each disagreement with both checks.

    python3 tests/friction_differential.py --clunk build/tools/clunk --seed 1 --count 150 --out /tmp/fd
"""
import argparse
import json
import os
import random
import subprocess
import sys


def scene(rng):
    n = rng.randint(2, 5)
    lines = []
    for i in range(n):
        lines += ["[[inertia]]", f'name = "J{i + 1}"', f"J = {rng.choice([0.01, 0.02, 0.05, 0.1])}"]
    for i in range(n - 1):
        lines += ["[[element]]", f'name = "e{i + 1}"', f'from = "J{i + 1}"', f'to = "J{i + 2}"',
                  f"k = {rng.choice([100.0, 300.0, 1000.0, 5e4])}"]
        if rng.random() < 0.5:
            lines.append(f"c = {rng.choice([0.05, 0.1, 0.5])}")
        r = rng.random()
        if r < 0.4:
            lines.append(f"friction = {rng.choice([0.5, 1.0, 3.0, 5.5])}")
        elif r < 0.7:
            lines.append(f"clearance = {rng.choice([0.001, 0.002, 0.005])}")
    lines += ["[[element]]", 'name = "g"', f'from = "J{rng.randint(1, n)}"', 'to = "ground"',
              f"k = {rng.choice([100.0, 400.0, 1000.0])}"]
    if rng.random() < 0.7:
        lines.append(f"friction = {rng.choice([0.3, 0.5, 1.0, 5.5])}")
    Tm, dTm = rng.choice([0.0, 0.0, 1.0, 4.0]), rng.choice([-10.0, -5.0, 5.0, 10.0])
    ta = rng.choice([0.0, 0.01])
    tb = ta + rng.choice([0.01, 0.02, 0.05])
    lines += ["[[excitation]]", 'type = "ramp"', f'inertia = "J{rng.randint(1, n)}"', f"Tm = {Tm}", f"dTm = {dTm}",
              f"ta = {ta}", f"tb = {tb}", "[time]", "t_end = 0.1"]
    return "\n".join(lines) + "\n"


def compare(clunk, path, rtol, timeout_s):
    try:
        p = subprocess.run([clunk, "simulate", "--scene", path, "--compare", "--events", "located", "--rtol", str(rtol)],
                           capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return "timeout", ""
    events = [line for line in p.stdout.splitlines() if line.startswith("events:")]
    return p.returncode, events[0] if events else (p.stdout + p.stderr).strip()[-300:]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clunk", required=True, help="the clunk binary")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--count", type=int, default=150)
    ap.add_argument("--rtol", type=float, default=1e-10, help="the BDF's relative tolerance (default 1e-10)")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds per run before it counts as a hang")
    ap.add_argument("--out", required=True, help="directory for the scene files")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rng = random.Random(a.seed)
    summary = {"scenes": a.count, "exit_codes": {}, "agree": 0, "disagree": []}
    for i in range(a.count):
        path = os.path.join(a.out, f"s{a.seed}_{i}.toml")
        with open(path, "w") as f:
            f.write(scene(rng))
        rc, events = compare(a.clunk, path, a.rtol, a.timeout)
        summary["exit_codes"][str(rc)] = summary["exit_codes"].get(str(rc), 0) + 1
        if rc == 0 and "0 missing, 0 spurious" in events:
            summary["agree"] += 1
        else:
            again = compare(a.clunk, path, 1e-12, a.timeout) if rc == 0 else (rc, "")
            summary["disagree"].append({"scene": path, "exit": rc, "events": events, "at_rtol_1e-12": again[1]})
    json.dump(summary, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
