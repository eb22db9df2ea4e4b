#!/usr/bin/env bash
# The ctest fixture paper_output: one `clunk paper` run that the CLI suites read (cli, cli_outputs,
# report_render) instead of running it each. Writes OUT/paper/ (the report), OUT/stdout, OUT/stderr and
# OUT/rc (the exit code), and exits with clunk's code so that a failing paper fails here first.
# Usage: paper_fixture.sh CLUNK_BINARY OUT
set -u
clunk=$1
out=$2
rm -rf "$out"
mkdir -p "$out"
"$clunk" paper --out "$out/paper" >"$out/stdout" 2>"$out/stderr"
rc=$?
echo "$rc" >"$out/rc"
exit "$rc"
