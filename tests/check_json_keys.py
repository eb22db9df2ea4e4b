#!/usr/bin/env python3
"""Checks every numeric key of the JSON outputs given against the naming scheme of doc/outputs.md ("Names").

check_json_keys.py FILE...   (directories are walked for *.json; a .jsonl file is one JSON value a line, as the
                              sweep's tables)
A number (or a list of numbers) is named by the key it sits under. That key must end in a unit of the
scheme (t_s, Tm_N_m, Q2_J, Q3_rad_s2, f_n_Hz, lambda_re_1_s, phase_deg, decomposition_bytes, ...), carry a
dimensionless ending (_fraction, _percent, _normalised, _rel) or the corr_ prefix, or be one of the
documented dimensionless names (counts, settings, indices). Objects keyed by a name or a label (Q1 and
first_impact_at per element, deviations per point) hold dimensionless counts and ratios; a sweep's
parameter columns are scene parameter paths (element.k23.clearance: units in doc/scene-format.md). Prints one line
per bad key and exits 1 if there was any.
"""
import json
import re
import sys

from check_columns import files_of

UNITS = ("s", "m", "m_s2", "m_s3", "rad", "rad_s", "rad_s2", "rad_s3", "rad2_s4", "N_m", "J", "Hz", "1_s", "deg", "bytes", "signal", "signal2")
DIMENSIONLESS_ENDINGS = ("_fraction", "_percent", "_normalised", "_rel")
DIMENSIONLESS = {
    # counts
    "case", "cases", "events", "primaries", "secondaries", "single_sided", "segments", "configurations",
    "cache_hits", "cache_evictions",
    "evaluations", "root_iterations", "scan_intervals", "unresolved_tangencies", "steps", "rhs_evaluations",
    "jacobian_evaluations", "rejected_steps", "restarts", "matched", "missing", "spurious", "exact_events",
    "bdf_events", "with_crossing", "with_impact", "samples", "rank", "breakaways", "breakaways_before_d", "sticks", "friction_sign_changes", "bdf_steps",
    # indices, signs and contact states
    "j", "k", "mode", "side", "direction", "from", "to",
    # dimensionless quantities and settings
    "zeta", "mode_zeta", "max_condition", "ratios", "rtol", "atol", "undamped_shapes", "shape_re", "shape_im",
    "ramp_effect_median", "ramp_effect_max", "max_events", "max_events_per_instant", "max_scan_intervals",
    "max_steps", "threads", "clunk_sweep_journal",
}
LABEL_KEYED = {"Q1", "first_impact_at", "deviations"}
PARAMETER_PATH = re.compile(r"(inertia|element|excitation|initial|time|metrics|map)\.[A-Za-z0-9_.-]+")
UNIT_PATTERN = re.compile(r".+_(?:" + "|".join(re.escape(u) for u in UNITS) + r")")


def numeric(v):
    if isinstance(v, bool):
        return False
    if isinstance(v, (int, float)):
        return True
    return isinstance(v, list) and v != [] and all(numeric(x) or x is None for x in v) and any(numeric(x) for x in v)


def ok(key):
    return (UNIT_PATTERN.fullmatch(key) or key in DIMENSIONLESS or key.startswith("corr_")
            or key.endswith(DIMENSIONLESS_ENDINGS) or PARAMETER_PATH.fullmatch(key))


def walk(v, key, labelled, bad, seen):
    if isinstance(v, dict):
        for k, x in v.items():
            walk(x, k, labelled or k in LABEL_KEYED, bad, seen)
    elif numeric(v):
        if key is None:
            bad.add("(a number outside any object)")
        elif not labelled:
            seen.add(key)
            if not ok(key):
                bad.add(key)
    elif isinstance(v, list):
        for x in v:
            walk(x, key, labelled, bad, seen)


def main():
    files = files_of(sys.argv[1:], ".json")
    nbad, keys = 0, set()
    for f in files:
        bad = set()
        with open(f, encoding="utf-8") as fh:
            values = [json.loads(l) for l in fh if l.strip()] if f.endswith(".jsonl") else [json.load(fh)]
        for v in values:
            walk(v, None, False, bad, keys)
        for k in sorted(bad):
            print(f"FAIL json keys: {f}: '{k}' carries a number but no unit and is not a documented dimensionless name")
        nbad += len(bad)
    if not files:
        print("FAIL json keys: no JSON file given")
    print(f"checked {len(files)} JSON file(s), {len(keys)} numeric key(s), {nbad} bad key(s)")
    return 1 if nbad or not files else 0


if __name__ == "__main__":
    sys.exit(main())
