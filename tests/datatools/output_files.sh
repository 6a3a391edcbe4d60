#!/usr/bin/env bash
# Outputs are never written through a planted link or into a device, FIFO or directory
# (port/os/include/motionflow/port/output_file.hpp): a symlink at the old fixed temporary name
# PATH.tmp is not touched; a symlink, FIFO, directory or /dev/full at an output name is refused
# with the path and the reason, and stays what it was. transform, train, synth, recognize, plan, eval,
# record and replay --log. Under a file-size limit the write fails with EFBIG and is reported. As root (CI) the device is a copy of /dev/full made with mknod.
# Usage: output_files.sh MOTIONFLOW DEMOS_DIR WORK_DIR
# record and replay refuse before they start DDS; a build that did not (the old code) would run
# on loopback domains 211 / 212 for a second.
set -u
source "$(dirname "$0")/lib.sh" "$@"
victim="$W/victim"
reset_victim() { echo "precious" >"$victim"; }
victim_intact() {  # what
  if [ "$(cat "$victim")" != "precious" ]; then echo "FAIL: $1: the link's target was overwritten"; fail=1; return 1; fi
}
expect_written() {  # what, file, command...
  local what="$1" file="$2"; shift 2
  local out
  if ! out=$(timeout 60 "$@" 2>&1 </dev/null); then echo "FAIL: $what: $out"; fail=1; return; fi
  if [ ! -f "$file" ] || [ -L "$file" ] || [ ! -s "$file" ]; then echo "FAIL: $what: $file not written"; fail=1; return; fi
  echo "ok: $what"
}
no_temp_left() {  # dir
  local left
  left=$(find "$1" -maxdepth 1 -name '.*.tmp' | head -n1)
  if [ -n "$left" ]; then echo "FAIL: a temporary file was left behind: $left"; fail=1; fi
}

# --- per tool with one output file (the option giving it last): a symlink at the old fixed
# temporary name PATH.tmp is not used and the output is written; a symlink at the output name is
# refused and stays a link. The link's target is never changed.
for tool in transform train recognize plan synth; do
  case $tool in
    transform) cmd=("$MF" transform "$FX/test.csv" -o) ;;
    train) cmd=("$MF" train "$FX/train.csv" -q -o) ;;
    recognize) cmd=("$MF" recognize "$W/train.out" "$FX/test.csv" -q -o) ;;  # the model train wrote
    plan) cmd=("$MF" plan "$W/train.out" "$FX/test.csv" -q -o) ;;
    synth) cmd=("$MF" synth --per-mode 2 --out-all) ;;
  esac
  reset_victim
  ln -s "$victim" "$W/$tool.out.tmp"
  expect_written "$tool, a symlink at the old PATH.tmp" "$W/$tool.out" "${cmd[@]}" "$W/$tool.out"
  victim_intact "$tool with PATH.tmp -> victim"
  ln -s "$victim" "$W/$tool.link"
  expect_refused "$tool, the output a symlink" "$tool.link: is a symbolic link: refused" "${cmd[@]}" "$W/$tool.link"
  victim_intact "$tool with the output -> victim"
  [ -L "$W/$tool.link" ] || { echo "FAIL: $tool replaced the link"; fail=1; }
done
# train refuses its output before it trains (training takes seconds, minutes under ASan): the
# line it prints when training starts must not appear.
if out=$(timeout 60 "$MF" train "$FX/train.csv" -o "$W/train.link" 2>&1 </dev/null); then
  echo "FAIL: train to a symlink succeeded"; fail=1
elif printf '%s\n' "$out" | grep -q '^motionflow train: '; then
  echo "FAIL: train started training before refusing its output: $out"; fail=1
else
  echo "ok: train refuses its output before training"
fi
# synth -o DIR: its two files checked before either is written.
mkdir -p "$W/synth" && ln -s "$victim" "$W/synth/train.csv.tmp" && ln -s "$victim" "$W/synth/test.csv"
expect_refused "synth -o DIR with DIR/test.csv a symlink" "test.csv: is a symbolic link: refused" \
  "$MF" synth -o "$W/synth" --per-mode 2
victim_intact "synth DIR/test.csv -> victim"
[ ! -e "$W/synth/train.csv" ] || { echo "FAIL: synth wrote train.csv before refusing test.csv"; fail=1; }
rm "$W/synth/test.csv"
expect_written "synth -o DIR with DIR/train.csv.tmp a symlink" "$W/synth/train.csv" "$MF" synth -o "$W/synth" --per-mode 2
victim_intact "synth DIR/train.csv.tmp -> victim"
no_temp_left "$W"
no_temp_left "$W/synth"
# A fresh file gets 0666 minus the umask, as fopen gives it.
(umask 022 && "$MF" transform "$FX/test.csv" -o "$W/mode.csv" >/dev/null) || { echo "FAIL: transform -o mode.csv"; fail=1; }
[ "$(stat -c %a "$W/mode.csv")" = 644 ] || { echo "FAIL: mode of a new output is $(stat -c %a "$W/mode.csv"), expected 644"; fail=1; }
# An existing regular file is replaced.
echo old >"$W/again.csv"
expect_written "transform over an existing regular file" "$W/again.csv" "$MF" transform "$FX/test.csv" -o "$W/again.csv"
[ "$(head -c 4 "$W/again.csv")" = demo ] || { echo "FAIL: again.csv not replaced"; fail=1; }

# --- a file-size limit (ulimit -f, in KiB): the write fails with EFBIG, reported like any write
# error (exit 1, "File too large"), not SIGXFSZ (exit 153); the temporary file is removed and an
# existing output left as it was. transform (a CSV) and train (a model file: 4 demos, fuzz preset).
fsize_limited() {  # what limit_kib file command...
  local what="$1" lim="$2" file="$3"; shift 3
  local out rc
  echo old >"$file"
  out=$( (ulimit -f "$lim"; exec timeout 60 "$@") 2>&1 </dev/null); rc=$?
  if [ $rc -ne 1 ] || ! grep -qF "File too large" <<<"$out"; then
    echo "FAIL: $what under ulimit -f $lim: exit $rc (153 = SIGXFSZ), expected 1 with 'File too large': $out"; fail=1
  elif [ "$(cat "$file")" != old ]; then echo "FAIL: $what under ulimit -f $lim: $file changed"; fail=1
  else echo "ok: $what under ulimit -f $lim: $(grep -F "File too large" <<<"$out" | head -n1)"; fi
}
fsize_limited "transform" 16 "$W/big.csv" "$MF" transform "$FX/test.csv" -o "$W/big.csv"
awk -F, 'NR == 1 || $1 ~ /_0[12]$/ && ($2 == "left_swipe" || $2 == "right_swipe")' "$FX/train.csv" >"$W/four.csv"
fsize_limited "train" 2 "$W/big.mfm" "$MF" train "$W/four.csv" --preset fuzz -k 2 -q -o "$W/big.mfm"
no_temp_left "$W"

# --- a device, a FIFO, a directory at the output name: refused, left as they were.
# As root, a copy of /dev/full (the same device, 1:7) in W: a build that replaced it (the old
# code did) must not take the system's /dev/full with it. Otherwise /dev/full itself (which a
# user cannot replace anyway).
full=/dev/full
if [ "$(id -u)" = 0 ] && mknod -m 666 "$W/full" c 1 7 2>/dev/null; then full="$W/full"; else
  echo "note: not root (or no mknod): /dev/full itself, which this user could not replace anyway"; fi
expect_refused "transform -o a copy of /dev/full" "$full: is a character device, not a regular file: refused" \
  "$MF" transform "$FX/test.csv" -o "$full"
[ -c "$full" ] || { echo "FAIL: $full is no longer a character device"; fail=1; }
mkfifo "$W/fifo.csv" || exit 1
expect_refused "transform -o FIFO" "fifo.csv: is a FIFO, not a regular file: refused" "$MF" transform "$FX/test.csv" -o "$W/fifo.csv"
[ -p "$W/fifo.csv" ] || { echo "FAIL: the FIFO was replaced"; fail=1; }
mkdir "$W/dir.csv"
expect_refused "transform -o directory" "dir.csv: is a directory, not a regular file: refused" \
  "$MF" transform "$FX/test.csv" -o "$W/dir.csv"

# --- eval: one output name a symlink, another run's a FIFO; refused before any work.
mkdir -p "$W/eval1" "$W/eval2"
reset_victim
ln -s "$victim" "$W/eval1/rms.csv"
expect_refused "eval, rms.csv a symlink" "rms.csv: is a symbolic link: refused" \
  "$MF" eval --train "$FX/train.csv" --test "$FX/test.csv" --out "$W/eval1" --model "$FX/../models/baxter-sbc-double.mfm" --no-plots \
  --no-ablation --no-mip-tuning --obstacle-runs 1 --ratios 1.0 -q
victim_intact "eval rms.csv -> victim"
mkfifo "$W/eval2/summary.txt"
expect_refused "eval, summary.txt a FIFO" "summary.txt: is a FIFO, not a regular file: refused" \
  "$MF" eval --train "$FX/train.csv" --test "$FX/test.csv" --out "$W/eval2" --model "$FX/../models/baxter-sbc-double.mfm" --no-plots \
  --no-ablation --no-mip-tuning --obstacle-runs 1 --ratios 1.0 -q
[ -p "$W/eval2/summary.txt" ] || { echo "FAIL: eval replaced the FIFO"; fail=1; }
[ -z "$(ls "$W/eval2" | grep -v summary.txt)" ] || { echo "FAIL: eval wrote outputs before refusing: $(ls "$W/eval2")"; fail=1; }

# --- record: a CSV name in DIR a symlink; replay --log a symlink.
if "$MF" record --help >/dev/null 2>&1; then
  mkdir -p "$W/rec"
  echo keep >"$W/rec/intentions.csv"
  ln -s "$victim" "$W/rec/plans.csv"
  expect_refused "record, DIR/plans.csv a symlink" "plans.csv: is a symbolic link: refused" \
    "$MF" record -o "$W/rec" --duration 1 --loopback --domain 211
  victim_intact "record DIR/plans.csv -> victim"
  [ "$(cat "$W/rec/intentions.csv")" = keep ] || { echo "FAIL: record truncated intentions.csv before refusing"; fail=1; }
  mkdir -p "$W/rec2" && mkfifo "$W/rec2/status.csv"
  expect_refused "record, DIR/status.csv a FIFO" "status.csv: is a FIFO, not a regular file: refused" \
    "$MF" record -o "$W/rec2" --duration 1 --loopback --domain 211
  ln -s "$victim" "$W/log.csv"
  expect_refused "replay --log symlink" "log.csv: is a symbolic link: refused" \
    "$MF" replay "$FX/test.csv" --demo center_handover_11 --speed 100 --log "$W/log.csv" --loopback --domain 212
  victim_intact "replay --log log.csv -> victim"
else
  echo "note: record / replay not built (no DDS): their cases skipped"
fi
exit $fail
