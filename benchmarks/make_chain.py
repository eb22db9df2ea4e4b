#!/usr/bin/env python3
"""A chain scene for the large-model benchmarks: N inertias in series to ground, C of the N springs with a clearance.

    benchmarks/make_chain.py N C > chain.toml

Parameters (stated, not from a vehicle): J_i = 0.01 + 0.04 (i mod 5) kg m^2; k_i = 1e5 N m/rad, c_i = 0.5 N m s/rad;
the last spring (to ground) 1400 N m/rad, 2.95 N m s/rad as the paper's k5; clearances 1 mrad on every (N/C)-th spring
from the second; the paper's tip-out (80 N m to 0 between 0.025 and 0.075 s) on the first inertia; 0.5 s.
"""
import sys

n, c = int(sys.argv[1]), int(sys.argv[2])
if not (1 <= c < n):
    sys.exit("need 1 <= C < N")
step = max(1, (n - 1) // c)
gaps = {1 + step * j for j in range(c)}
out = [f'name = "chain{n}x{c}"']
for i in range(n):
    out += ["[[inertia]]", f'name = "J{i + 1}"', f"J = {0.01 + 0.04 * (i % 5)}"]
for i in range(n):
    last = i == n - 1
    out += ["[[element]]", f'name = "k{i + 1}"', f'from = "J{i + 1}"', f'to = "{"ground" if last else f"J{i + 2}"}"',
            f"k = {1400.0 if last else 1e5}", f"c = {2.95 if last else 0.5}"]
    if i in gaps:
        out.append("clearance = 0.001")
out += ["[excitation]", 'type = "ramp"', 'inertia = "J1"', "Tm = 80.0", "dTm = -80.0", "ta = 0.025", "tb = 0.075",
        "[time]", "t_end = 0.5"]
print("\n".join(out))
