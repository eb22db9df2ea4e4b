#!/usr/bin/env python3
"""Checks the header of every CSV file given against the naming scheme of doc/outputs.md ("Names").

check_columns.py FILE...   (directories are walked for *.csv)
A column is a quantity with its unit in the name (theta_J3_rad, omega_J3_rad_s, alpha_J3_rad_s2,
psi_k23_rad, psi_dot_k23_rad_s, torque_k23_N_m, Te_J1_N_m, state_k23, friction_state_damper, Q2_J ... Q7star_rad_s2, at a point Q2_d_J, t_d_s),
a dimensionless name from the fixed list, or a scene parameter path (a sweep's parameters; units in
doc/scene-format.md). Prints one line per bad column and exits 1 if there was any.
"""
import os
import re
import sys

NAME = r"[A-Za-z_][A-Za-z0-9_-]*"
POINT = r"(_[defgh])?"
QUANTITY = [
    r"t_s",
    rf"t_[cdefgh]_s",
    rf"theta_{NAME}_rad",
    rf"omega_{NAME}_rad_s",
    rf"alpha_{NAME}_rad_s2",
    rf"Te_{NAME}_N_m",
    rf"psi_{NAME}_rad",
    rf"psi_dot_{NAME}_rad_s",
    rf"torque_{NAME}_N_m",
    # the sampled time histories' integer codes: a nonlinear element's state, a friction element's state
    rf"state_{NAME}", rf"friction_state_{NAME}",
    rf"Q2{POINT}_J", rf"Q3{POINT}_rad_s2", rf"Q4{POINT}_rad_s", rf"Q5{POINT}_N_m", rf"Q6{POINT}_rad_s2",
    rf"Q7{POINT}_rad2_s4", rf"Q7star{POINT}_rad_s2",
    rf"psi_ddot0_{NAME}_rad_s2", rf"psi_hat_{NAME}_rad", rf"psi_dot_impact_{NAME}_rad_s",
    r"gamma_deg", r"gamma_star_deg", r"Tm_N_m", r"dTm_N_m", r"peak_alpha_rad_s2", r"dissipated_J",
    # the open-question studies (clunk study): the linear zero crossing and the placements' means
    r"t_zero_s", r"ramp_time_s", r"phase_deg", r"phase_lo_deg", r"phase_hi_deg", rf"amplitude_{NAME}_rad",
    rf"mode_psi_dot_{NAME}_rad_s", r"mean_abs_Q4_rad_s", r"mean_abs_Q5_N_m", r"mean_Q6_rad_s2", r"mean_Q7star_rad_s2",
    r"max_Q7star_rad_s2", r"mean_t_d_s",
    # the friction study (clunk study friction): the friction of the element studied, its friction work
    rf"friction_{NAME}_N_m", r"friction_work_J",
]
DIMENSIONLESS = {
    "case", "j", "k", "point", "label", "side", "kind", "depth_fraction", "Q1", "primaries", "secondaries",
    "single_sided", "ratio", "mean_deviation", "cases", "error", "events", "peak_alpha_body", "termination",
    "segments", "configurations", "evaluations", "root_iterations", "scan_intervals", "max_condition",
    "direction", "zero_direction", "during_ramp", "side_d", "placement", "first_element", "rank", "with_impact",
    "median_Q4_normalised", "median_Q7star_normalised", "median_Q7star_cell_normalised",
    "breakaways", "breakaways_before_d", "sticks",
}
PARAMETER_PATH = re.compile(r"(inertia|element|excitation|initial|time|metrics|map)\.[A-Za-z0-9_.-]+")
PATTERN = re.compile("|".join(f"(?:{q})" for q in QUANTITY))


def header(path):
    with open(path, encoding="utf-8") as f:
        for line in f:
            if not line.startswith("#"):
                return line.rstrip("\r\n").split(",")
    return []


def ok(col):
    return PATTERN.fullmatch(col) or col in DIMENSIONLESS or PARAMETER_PATH.fullmatch(col)


def files_of(args, ext):
    """The files given, directories walked for files ending in ext."""
    files = []
    for a in args:
        if os.path.isdir(a):
            files += sorted(os.path.join(d, f) for d, _, fs in os.walk(a) for f in fs if f.endswith(ext))
        else:
            files.append(a)
    return files


def main():
    files = files_of(sys.argv[1:], ".csv")
    bad = [(f, c) for f in files for c in header(f) if not ok(c)]
    for f, c in bad:
        print(f"FAIL columns: {f}: '{c}' does not follow the naming scheme")
    if not files:
        print("FAIL columns: no CSV file given")
    print(f"checked {len(files)} CSV file(s), {len(bad)} bad column(s)")
    return 1 if bad or not files else 0


if __name__ == "__main__":
    sys.exit(main())
