#!/usr/bin/env python3
"""Writes doc/scenes/tip-in-trace.csv, the measured-like engine torque trace of doc/scenes/tip-in-trace.toml.

Usage: scripts/tip-in-trace.py [OUT]   (default doc/scenes/tip-in-trace.csv; run from the repository root)

A tip-in as a logger at 2 kHz would record it: coast at -10 N m, the pedal pressed at 0.03 s and the
torque rising along a smooth S-curve to 80 N m over 0.04 s, a firing ripple of 4 N m at 50 Hz (second
order of a four-cylinder engine at 1500 rpm), and deterministic measurement noise of at most 0.5 N m;
values quantised to 0.01 N m. 501 rows over [0, 0.25] s. The output is the same on every run.
"""
import math
import random
import sys


def torque(t, noise):
    rise = min(max((t - 0.03) / 0.04, 0.0), 1.0)
    s_curve = rise * rise * (3.0 - 2.0 * rise)
    return -10.0 + 90.0 * s_curve + 4.0 * math.sin(2.0 * math.pi * 50.0 * t) + noise


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "doc/scenes/tip-in-trace.csv"
    rng = random.Random(20)
    with open(out, "w", newline="\n") as f:
        f.write("# measured-like tip-in (scripts/tip-in-trace.py): engine torque at 2 kHz, N m\n")
        f.write("t_s,engine_rpm,T_N_m\n")
        for k in range(501):
            t = k / 2000.0
            noise = 0.5 * (2.0 * rng.random() - 1.0)
            f.write(f"{t:.4f},1500,{torque(t, noise):.2f}\n")


if __name__ == "__main__":
    main()
