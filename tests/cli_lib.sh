# Shared by the CLI test scripts (sourced): a temporary directory, and check NAME RC STDERR_SUBSTRING -- cmd...
# which runs cmd and checks its exit code, that its stderr holds the substring, and that an error is one line.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check_to() {  # check_to FILE NAME EXPECTED_RC EXPECTED_STDERR_SUBSTRING -- command...: stdout into FILE
  local to=$1 name=$2 want=$3 msg=$4
  shift 5
  "$@" >"$to" 2>"$tmp/err"
  local rc=$?
  if [ "$rc" -ne "$want" ]; then echo "FAIL $name: exit $rc, expected $want"; cat "$tmp/err"; fail=1; return; fi
  if [ -n "$msg" ] && ! grep -qF -- "$msg" "$tmp/err"; then echo "FAIL $name: stderr lacks '$msg'"; cat "$tmp/err"; fail=1; return; fi
  if [ "$want" -ne 0 ] && [ "$(wc -l <"$tmp/err")" -ne 1 ]; then echo "FAIL $name: error is not one line"; cat "$tmp/err"; fail=1; return; fi
  echo "ok   $name"
}
check() {  # check NAME EXPECTED_RC EXPECTED_STDERR_SUBSTRING -- command...: stdout into $tmp/out
  check_to "$tmp/out" "$@"
}
shared_paper() {  # shared_paper: one `clunk paper` run in $paper (its stdout in $paper_stdout, stderr in $paper_stderr)
  # Under ctest the fixture paper_output (tests/paper_fixture.sh) has run it once for every suite and names its
  # directory in CLUNK_TEST_PAPER_DIR; a script run by hand runs it itself.
  local dir=${CLUNK_TEST_PAPER_DIR:-}
  if [ -z "$dir" ]; then
    dir=$tmp/shared-paper
    "$(dirname "${BASH_SOURCE[0]}")/paper_fixture.sh" "$clunk" "$dir"
  fi
  paper=$dir/paper paper_stdout=$dir/stdout paper_stderr=$dir/stderr
  if [ "$(cat "$dir/rc" 2>/dev/null)" = 0 ]; then echo "ok   paper (shared run in $dir)"
  else echo "FAIL paper: exit $(cat "$dir/rc" 2>/dev/null || echo '(no run)')"; cat "$paper_stderr" 2>/dev/null; fail=1; fi
}
