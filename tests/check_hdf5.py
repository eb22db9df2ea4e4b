#!/usr/bin/env python3
"""Reads clunk's HDF5 outputs back with h5py and compares them with the CSV and JSON of the same run.

check_hdf5.py simulate RUN.h5 RUN.csv RUN.json   /samples equals the CSV column for column (bit for bit),
                                                 /events equals the JSON's events, provenance attributes
check_hdf5.py map MAP.h5 CSV_DIR                 each group (q1, metrics, deviations) equals CSV_DIR's CSV
Exits 1 with one line per difference.
"""
import hashlib
import json
import sys

import h5py
import numpy as np
import pandas as pd


def provenance(f, errors):
    for k in ("clunk_version", "git_commit", "command_line", "scene_sha256", "scene_toml", "solver"):
        if k not in f.attrs:
            errors.append(f"attribute {k} missing")
    text = f.attrs.get("scene_toml", "")
    text = text.decode() if isinstance(text, bytes) else text
    sha = f.attrs.get("scene_sha256", "")
    sha = sha.decode() if isinstance(sha, bytes) else sha
    if hashlib.sha256(text.encode()).hexdigest() != sha:
        errors.append("scene_sha256 is not the hash of scene_toml")
    json.loads(f.attrs["command_line"])


def same_table(group, csv_path, errors):
    df = pd.read_csv(csv_path, comment="#", float_precision="round_trip", keep_default_na=False, na_values=["NaN"])
    cols = [c.decode() if isinstance(c, bytes) else c for c in group.attrs["columns"]]
    if cols != list(df.columns):
        errors.append(f"{group.name}: columns {cols} differ from {csv_path}'s {list(df.columns)}")
        return
    for c in cols:
        h = group[c][:]
        if h.dtype.kind in "OS":
            h = np.array([x.decode() if isinstance(x, bytes) else x for x in h])
            ok = list(h) == [str(x) for x in df[c]]
        elif h.dtype.kind == "f":
            ok = np.array_equal(h, df[c].to_numpy(dtype=float), equal_nan=True)
        else:
            ok = np.array_equal(h, df[c].to_numpy())
        if not ok:
            errors.append(f"{group.name}/{c} differs from {csv_path}")


def main():
    errors = []
    if sys.argv[1] == "simulate":
        h5, csv, js = sys.argv[2:5]
        with h5py.File(h5, "r") as f:
            provenance(f, errors)
            same_table(f["samples"], csv, errors)
            ev = json.load(open(js))["events"]
            e = f["events"]
            got = [(float(t), n.decode() if isinstance(n, bytes) else n, int(a), int(b), bool(fr))
                   for t, n, a, b, fr in zip(e["t_s"][:], e["element"][:], e["from"][:], e["to"][:], e["friction"][:])]
            want = [(x["t_s"], x["element"], x["from"], x["to"], x.get("friction", False)) for x in ev]
            if got != want:
                errors.append(f"/events differ from the JSON's ({len(got)} against {len(want)})")
            if len(want) < 10:
                errors.append("too few events to compare")
    else:
        h5, d = sys.argv[2:4]
        with h5py.File(h5, "r") as f:
            provenance(f, errors)
            for g in ("q1", "metrics", "deviations"):
                same_table(f[g], f"{d}/{g}.csv", errors)
    for e in errors:
        print("FAIL hdf5:", e)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
