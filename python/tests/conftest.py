"""Fixtures of the clunk Python suite. ctest sets PYTHONPATH (build/python), CLUNK_CLI (the clunk binary) and
CLUNK_SOURCE_DIR; run by hand as
  PYTHONPATH=build/python CLUNK_CLI=build/tools/clunk CLUNK_SOURCE_DIR=. /usr/bin/python3 -m pytest python/tests"""

import json
import os
import pathlib
import subprocess

import pytest


@pytest.fixture(scope="session")
def source_dir():
    return pathlib.Path(os.environ.get("CLUNK_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def cli():
    """Runs the clunk command line: cli(args..., expect=0) -> (stdout, stderr)."""
    binary = os.environ.get("CLUNK_CLI")
    if not binary:
        pytest.fail("CLUNK_CLI is not set (the path of the clunk binary)")

    def run(*args, expect=0):
        p = subprocess.run([binary, *map(str, args)], capture_output=True, text=True, timeout=300)
        assert p.returncode == expect, p.stderr
        return p.stdout, p.stderr

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    return lambda *args: json.loads(cli(*args, "--json")[0])
