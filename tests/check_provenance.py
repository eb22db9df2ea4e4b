#!/usr/bin/env python3
"""Checks the provenance of clunk outputs (doc/outputs.md, "Provenance").

check_provenance.py json FILE...   every FILE is a JSON output with a provenance block whose scene_sha256 is
                                   the SHA-256 of its scene_toml (stability: of each listed scene)
check_provenance.py csv FILE...    every FILE starts with the provenance comment lines, the scene text
                                   rebuilt from them hashes to the scene_sha256 line, and pandas reads the
                                   table with comment="#" to the header's columns
Prints one line per failure and exits 1 if there was any.
"""
import hashlib
import json
import sys

KEYS = ("clunk_version", "git_commit", "command_line", "solver")


def sha(text):
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def check_json(path):
    errors = []
    with open(path, encoding="utf-8") as f:
        j = json.load(f)
    p = j.get("provenance") if isinstance(j, dict) else None
    if p is None:
        return [f"{path}: no provenance block"]
    errors += [f"{path}: provenance lacks {k}" for k in KEYS if k not in p]
    if not isinstance(p.get("command_line"), list) or not p["command_line"]:
        errors.append(f"{path}: command_line is not a non-empty list")
    scenes = [p] if "scene_toml" in p else p.get("scenes", [])
    if "scene_toml" not in p and "scenes" not in p and "input_sha256" not in p:
        errors.append(f"{path}: provenance names no scene and no input")
    for s in scenes:
        if sha(s["scene_toml"]) != s["scene_sha256"]:
            errors.append(f"{path}: scene_sha256 {s['scene_sha256']} is not the hash of scene_toml")
    return errors


def check_csv(path):
    errors = []
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    head = {}
    toml = []
    for line in lines:
        if not line.startswith("#"):
            break
        if line.startswith("# scene_toml| "):
            toml.append(line[len("# scene_toml| "):])
        elif ": " in line:
            k, v = line[2:].split(": ", 1)
            head[k] = v
    errors += [f"{path}: no '# {k}:' line" for k in KEYS if k not in head]
    if "scene_sha256" in head and sha("".join(t + "\n" for t in toml)) != head["scene_sha256"]:
        errors.append(f"{path}: the scene_toml lines do not hash to scene_sha256")
    if "command_line" in head and not isinstance(json.loads(head["command_line"]), list):
        errors.append(f"{path}: command_line is not a JSON array")
    if path.endswith(".csv"):
        import pandas as pd
        header = next(l for l in lines if not l.startswith("#")).split(",")
        df = pd.read_csv(path, comment="#")
        if list(df.columns) != header:
            errors.append(f"{path}: pandas columns {list(df.columns)[:4]}... differ from the header")
        if len(df) == 0:
            errors.append(f"{path}: pandas read no rows")
    return errors


def main():
    kind, files = sys.argv[1], sys.argv[2:]
    errors = []
    for f in files:
        errors += check_json(f) if kind == "json" else check_csv(f)
    for e in errors:
        print("FAIL provenance:", e)
    print(f"checked {len(files)} {kind} file(s), {len(errors)} failure(s)")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
