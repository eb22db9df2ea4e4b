#!/usr/bin/env bash
# Every failed write is seen (doc/outputs.md, "Exit codes"): a full standard output, a file-size limit, a
# full disk, a figure that gnuplot cut short, a signal that ends the run; names from a scene never reach a
# terminal or a report as control characters or markup; the same scene gives the same report bytes.
# Usage: cli_io_test.sh CLUNK_BINARY
# The tests on a small tmpfs need root (mount); they are skipped without it. The others need no mount:
# /dev/full, ulimit -f, a gnuplot stand-in on PATH.
set -u
clunk=$1
. "$(dirname "$0")/cli_lib.sh"
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3

# No file and no temporary of a failed run is left in directory $2 (test $1).
nothing_left() {
  local left
  left=$(ls -A "$2" 2>/dev/null)
  [ -z "$left" ] && return 0
  echo "FAIL $1: left behind: $left"
  fail=1
  return 1
}
hdf5=1
"$clunk" simulate --t-end 0.01 --csv "$tmp/probe.h5" --format hdf5 >/dev/null 2>&1 || hdf5=0
rm -f "$tmp/probe.h5"

# --- standard output: a failed write is exit 3, one line ----------------------------------------------------
if [ -w /dev/full ]; then
  check_to /dev/full stdout-full-json 3 "standard output: output: write failed" -- "$clunk" simulate --json
  check_to /dev/full stdout-full-text 3 "standard output" -- "$clunk" simulate
  check_to /dev/full stdout-full-modes 3 "standard output" -- "$clunk" modes --json
  check_to /dev/full stdout-full-map 3 "standard output" -- "$clunk" map --tm 60 --ratios 1 --json
  check_to /dev/full stdout-full-help 3 "standard output" -- "$clunk" simulate --help
else
  echo "skip stdout-full: no writable /dev/full"
fi
# Beyond the file-size limit: the process is not killed (SIGXFSZ, 153), the write fails and says so.
check_to "$tmp/big.json" stdout-file-size 3 "standard output: output: write failed" -- \
  bash -c 'ulimit -f 4; exec "$0" simulate --json --t-end 1' "$clunk"

# --- a file-size limit: exit 3, nothing left -----------------------------------------------------------------
mkdir "$tmp/fs"
check fsize-csv 3 "output: write failed: File too large" -- bash -c 'ulimit -f 8; exec "$0" simulate --csv "$1/a.csv" --t-end 1' "$clunk" "$tmp/fs"
nothing_left fsize-csv "$tmp/fs"
if [ "$hdf5" -eq 1 ]; then
  # HDF5's ids are all closed on the error path: no crash in its exit handler (SIGSEGV, 139).
  check fsize-hdf5 3 "a.h5" -- bash -c 'ulimit -f 8; exec "$0" simulate --csv "$1/a.h5" --format hdf5 --t-end 1' "$clunk" "$tmp/fs"
  nothing_left fsize-hdf5 "$tmp/fs"
else
  echo "skip fsize-hdf5: clunk built without HDF5"
fi
# A data file of an output directory beyond the limit: exit 3, no staging directory, nothing moved in.
mkdir "$tmp/fs/o"
check fsize-outdir 3 "output: write failed: File too large" -- bash -c 'ulimit -f 64; exec "$0" phase --out "$1/o"' "$clunk" "$tmp/fs"
nothing_left fsize-outdir "$tmp/fs/o"

# --- a figure that gnuplot cut short and still exited 0 (a full disk): exit 4, named, no bad file ------------
# The stand-in writes the first bytes of each figure, as gnuplot does when the disk fills, and exits 0.
mkdir -p "$tmp/bin"
cat >"$tmp/bin/gnuplot" <<'FAKE'
#!/bin/sh
out=$(sed -n "s/^set output '\([^']*\)'.*/\1/p" "$1")
case "$out" in
  *.png) printf '\211PNG\r\n\032\n\000\000\000\015IHDR\000\000' >"$out" ;;
  *.svg) printf '<?xml version="1.0"?>\n<svg xmlns="http://www.w3.org/2000/svg"><g><path d="M0 0' >"$out" ;;
esac
exit 0
FAKE
chmod +x "$tmp/bin/gnuplot"
check figure-cut 4 "phase/phase.png: gnuplot: rendering phase_png.gp wrote a bad file (cut short" -- \
  env PATH="$tmp/bin:$PATH" "$clunk" phase --out "$tmp/phase"
grep -qF "phase/phase.svg: gnuplot: rendering phase_svg.gp wrote a bad file (the attribute d of <path> is not closed)" "$tmp/err" ||
  { echo "FAIL figure-cut: the cut SVG is not named"; cat "$tmp/err"; fail=1; }
for f in phase.png phase.svg; do [ -e "$tmp/phase/$f" ] && { echo "FAIL figure-cut: the bad $f was left"; fail=1; }; done
for f in phase.csv phase_points.csv phase_png.gp; do [ -s "$tmp/phase/$f" ] || { echo "FAIL figure-cut: $f missing (the data stay)"; fail=1; }; done
ls -A "$tmp/phase" | grep -q clunk-staging && { echo "FAIL figure-cut: staging directory left behind"; fail=1; }
# The real gnuplot's figures pass the same check (no false alarm).
if command -v gnuplot >/dev/null; then
  check figure-whole 0 "" -- "$clunk" phase --out "$tmp/phase_ok"
fi

# --- a full disk (a small tmpfs; root only) -----------------------------------------------------------------
# Whatever fills the disk, a run ends with 3 (a data file failed: nothing moved in), 4 (a figure failed: it
# is absent) or 0, and every figure left is whole.
if [ "$(id -u)" -eq 0 ] && command -v gnuplot >/dev/null && mkdir "$tmp/disk" && mount -t tmpfs -o size=600k tmpfs "$tmp/disk" 2>/dev/null; then
  if [ "$hdf5" -eq 1 ]; then
    check full-disk-hdf5 3 "a.h5: output: HDF5" -- "$clunk" simulate --csv "$tmp/disk/a.h5" --format hdf5 --t-end 2
    nothing_left full-disk-hdf5 "$tmp/disk"
    check full-disk-csv 3 "a.csv: output: write failed: No space left on device" -- "$clunk" simulate --csv "$tmp/disk/a.csv" --t-end 2
    nothing_left full-disk-csv "$tmp/disk"
  fi
  for cmd in "map --tm 60,80 --ratios 1,1.2 --out" "controlled --out" "phase --out"; do
    for size in 600k 900k 1500k; do
      rm -rf "${tmp:?}/disk/o"  # first: a tmpfs does not shrink below what it holds
      mount -o remount,size=$size "$tmp/disk" || { echo "FAIL full-disk: cannot resize the tmpfs"; fail=1; continue; }
      # shellcheck disable=SC2086
      "$clunk" $cmd "$tmp/disk/o" >/dev/null 2>"$tmp/err"
      rc=$?
      name="full-disk $cmd ($size)"
      if [ "$rc" -ne 3 ] && [ "$rc" -ne 4 ] && [ "$rc" -ne 0 ]; then echo "FAIL $name: exit $rc"; cat "$tmp/err"; fail=1; continue; fi
      $py - "$tmp/disk/o" <<'PY' || { echo "FAIL $name: a bad figure was left (exit $rc)"; fail=1; continue; }
import glob, struct, sys, zlib, xml.dom.minidom
for p in glob.glob(sys.argv[1] + "/*.png"):
    d = open(p, "rb").read()
    assert d[:8] == b"\x89PNG\r\n\x1a\n", p
    i = 8
    while True:
        n, = struct.unpack(">I", d[i:i + 4])
        assert len(d) >= i + 12 + n, p
        assert zlib.crc32(d[i + 4:i + 8 + n]) == struct.unpack(">I", d[i + 8 + n:i + 12 + n])[0], p
        if d[i + 4:i + 8] == b"IEND":
            break
        i += 12 + n
for p in glob.glob(sys.argv[1] + "/*.svg"):
    xml.dom.minidom.parse(p)
PY
      ls -A "$tmp/disk/o" 2>/dev/null | grep -q clunk-staging && { echo "FAIL $name: staging left"; fail=1; continue; }
      [ "$rc" -eq 3 ] && [ -n "$(ls -A "$tmp/disk/o" 2>/dev/null)" ] && { echo "FAIL $name: exit 3 but files were moved in"; fail=1; continue; }
      echo "ok   $name: exit $rc"
    done
  done
  umount "$tmp/disk"
else
  echo "skip full-disk: needs root, gnuplot and a tmpfs mount"
fi

# --- signals that end a run: nothing half written is left ---------------------------------------------------
# SIGHUP (a closed terminal) while the CSV is being written: the temporary is removed, the process ends by
# the signal (128 + 1).
for sig in HUP TERM; do
  mkdir -p "$tmp/sig$sig"
  "$clunk" simulate --csv "$tmp/sig$sig/a.csv" --t-end 4 --rate 100000 --max-output-bytes 1e9 >/dev/null 2>&1 &
  pid=$!
  for _ in $(seq 1 500); do
    [ -n "$(ls -A "$tmp/sig$sig")" ] && break
    sleep 0.02
  done
  kill -"$sig" "$pid" 2>/dev/null
  { wait "$pid"; } 2>/dev/null  # no job report on stderr
  rc=$?
  want=$((128 + $(kill -l "$sig")))
  if [ "$rc" -ne "$want" ]; then echo "FAIL signal-$sig: exit $rc, expected $want (the run ended before the signal?)"; fail=1
  else nothing_left "signal-$sig" "$tmp/sig$sig" && echo "ok   signal-$sig"; fi
done

# SIGHUP while `clunk paper` stages its directory: the staging directory goes with the run.
mkdir -p "$tmp/sigdir"
"$clunk" paper --out "$tmp/sigdir/p" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 500); do
  ls -A "$tmp/sigdir/p" 2>/dev/null | grep -q clunk-staging && break
  sleep 0.02
done
kill -HUP "$pid" 2>/dev/null
{ wait "$pid"; } 2>/dev/null
rc=$?
if [ "$rc" -ne 129 ]; then echo "FAIL signal-HUP-staging: exit $rc, expected 129"; fail=1
else nothing_left signal-HUP-staging "$tmp/sigdir/p" && echo "ok   signal-HUP-staging"; fi

# --- names: control characters refused at the scene, escaped in messages; Markdown escaped in report.md ------
base=$("$clunk" simulate --json --t-end 0.01 | $py -c 'import json,sys; sys.stdout.write(json.load(sys.stdin)["provenance"]["scene_toml"])')
# The scene without its top-level name and reference (the lines before the first table).
strip_names() { printf '%s\n' "$base" | awk '/^\[/ { t = 1 } t || !/^(name|reference) = /'; }
{ echo 'name = "a\u001b[31mred"'; strip_names; } >"$tmp/esc.toml"
check name-esc 2 "esc.toml: name: contains a control character (byte 2)" -- "$clunk" simulate --scene "$tmp/esc.toml"
{ echo 'name = "x"'; echo 'reference = "bell\u0007"'; strip_names; } >"$tmp/bel.toml"
check name-bel 2 "bel.toml: reference: contains a control character" -- "$clunk" modes --scene "$tmp/bel.toml"
{ echo 'name = "nul\u0000"'; strip_names; } >"$tmp/nul.toml"
check name-nul 2 "nul.toml: name: contains a control character" -- "$clunk" report --scene "$tmp/nul.toml" --out "$tmp/nulr"
[ -e "$tmp/nulr" ] && [ -n "$(ls -A "$tmp/nulr")" ] && { echo "FAIL name-nul: files written"; fail=1; }
# A message quoting a key with ESC in it shows \x1b, not the byte.
{ printf '"k\\u001b[2J" = 1\n'; strip_names; } >"$tmp/key.toml"
check key-esc 2 '\x1b[2J' -- "$clunk" simulate --scene "$tmp/key.toml"
grep -q $'\x1b' "$tmp/err" && { echo "FAIL key-esc: ESC reached the terminal"; fail=1; }
# A scene file whose path holds ESC and a scene without a name: the SVG figures titled by the path parse.
{ strip_names; } >"$tmp/p"$'\x1b'"ath.toml"
check path-esc-report 0 "" -- "$clunk" report --scene "$tmp/p"$'\x1b'"ath.toml" --out "$tmp/rp"
for f in "$tmp"/rp/*.svg; do
  $py -c 'import sys, xml.dom.minidom; xml.dom.minidom.parse(sys.argv[1])' "$f" 2>/dev/null || { echo "FAIL path-esc-report: $f is not XML"; fail=1; }
done
# Markup in the scene's name and reference: shown as text in report.md (and report.html, as before).
{ echo 'name = "<script>alert(1)</script> *b* _i_ [l](x) |c|"'; echo 'reference = "<img src=x onerror=alert(1)> &amp;"'; strip_names; } >"$tmp/md.toml"
check report-markup 0 "" -- "$clunk" report --scene "$tmp/md.toml" --out "$tmp/rm"
# Outside the fenced scene text of the provenance (a code block, shown literally; its TOML string cannot
# end the fence, a line break in a name being refused).
awk '/^```/ { f = !f; next } !f' "$tmp/rm/report.md" >"$tmp/rm/md_text"
# Each: the markup with no backslash before it.
for bad in '<script' '<img' '&amp;' '\*b\*' '_i_' '\[l\]' '\|c\|'; do
  grep -qE -- "(^|[^\\])$bad" "$tmp/rm/md_text" && { echo "FAIL report-markup: report.md holds '$bad' unescaped"; fail=1; }
done
grep -qF '\<script\>alert(1)\</script\> \*b\* \_i\_ \[l\](x) \|c\|' "$tmp/rm/report.md" || { echo "FAIL report-markup: the escaped name is missing"; fail=1; }
grep -qF '(\<img src=x onerror=alert(1)\> \&amp;)' "$tmp/rm/report.md" || { echo "FAIL report-markup: the escaped reference is missing"; fail=1; }
grep -qF '&lt;script&gt;alert(1)&lt;/script&gt; *b* _i_ [l](x) |c|' "$tmp/rm/report.html" || { echo "FAIL report-markup: report.html does not show the name as text"; fail=1; }
grep -qF '<script' "$tmp/rm/report.html" && { echo "FAIL report-markup: report.html holds <script"; fail=1; }

# --- messages -----------------------------------------------------------------------------------------------
check csv-empty 2 "--csv: is empty" -- "$clunk" simulate --csv ""
check out-empty-map 2 "--out: is empty" -- "$clunk" map --tm 60 --ratios 1 --out ""
check out-empty-controlled 2 "--out: is empty" -- "$clunk" controlled --out ""
check out-empty-report 2 "--out: is empty" -- "$clunk" report --out ""
check rate-message 2 "clunk: command line: --rate: applies only with --csv or --compare" -- "$clunk" simulate --rate 100
grep -qF -- "--rate: --csv:" "$tmp/err" && { echo "FAIL rate-message: reads '--rate: --csv:'"; fail=1; }
# A directory that cannot be written: the reason is said.
mkdir "$tmp/ro"
ro_ok=0
if [ "$(id -u)" -eq 0 ]; then
  mount -t tmpfs -o ro,size=64k tmpfs "$tmp/ro" 2>/dev/null && ro_ok=1 && why="Read-only file system"
else
  chmod 555 "$tmp/ro" && ro_ok=1 && why="Permission denied"
fi
if [ "$ro_ok" -eq 1 ]; then
  check ro-out 2 "cannot write into the directory: $why" -- "$clunk" map --tm 60 --ratios 1 --out "$tmp/ro"
  check ro-out-new 2 "cannot create the directory: $why" -- "$clunk" map --tm 60 --ratios 1 --out "$tmp/ro/sub"
  check ro-csv 2 "cannot be written: $why" -- "$clunk" simulate --csv "$tmp/ro/a.csv"
  if [ "$(id -u)" -eq 0 ]; then umount "$tmp/ro"; else chmod 755 "$tmp/ro"; fi
else
  echo "skip ro: cannot make a read-only directory"
fi

# --- the same scene gives the same report, byte for byte (no wall time in it) --------------------------------
mkdir "$tmp/run1" "$tmp/run2"
(cd "$tmp/run1" && "$clunk" report --out r >/dev/null) && (cd "$tmp/run2" && "$clunk" report --out r >/dev/null) || { echo "FAIL report-bytes: report failed"; fail=1; }
for f in report.md report.html; do
  cmp -s "$tmp/run1/r/$f" "$tmp/run2/r/$f" && echo "ok   report-bytes $f" || { echo "FAIL report-bytes: $f differs between two runs"; diff "$tmp/run1/r/$f" "$tmp/run2/r/$f" | head -4; fail=1; }
done

exit $fail
