#!/usr/bin/env bash
# One finite but far-off stamp (t = 1e300 as a demo's last sample) must not make `motionflow
# train` or `motionflow transform --rate` resample without bound, nor `motionflow replay` send
# without pacing: each stops at once with an
# error naming the file, the demo and the limit, and leaves an existing output file as it was.
# Usage: far_stamp.sh MOTIONFLOW FIXTURE_DEMOS_DIR WORKDIR
set -euo pipefail
source "$(dirname "$0")/lib.sh" "$@"
# The first demo's last row gets t = 1e300 (still strictly increasing).
awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "t") tc = i; if ($i == "demo") dc = i }; print; next }
  { rows[NR] = $0; id[NR] = $dc } END {
    for (r = 2; r <= NR; r++) { if (id[r] == id[2] && id[r + 1] != id[2]) { split(rows[r], f, ","); f[tc] = "1e300"
      line = f[1]; for (i = 2; i <= length(f); i++) line = line "," f[i]; print line } else print rows[r] } }' \
  "$FX/train.csv" >"$W/far.csv"
grep -q ',1e300,' "$W/far.csv" || fail "could not plant the far stamp"
first=$(sed -n 2p "$W/far.csv" | cut -d, -f1)

check() {  # name, output file, command...
  local name="$1" out="$2" rc=0
  shift 2
  echo keep >"$out"
  timeout 30 "$@" >"$W/$name.txt" 2>&1 || rc=$?
  cat "$W/$name.txt"
  [ "$rc" -ne 124 ] || fail "$name did not stop within 30 s"
  [ "$rc" -ne 0 ] || fail "$name accepted a demo spanning 1e300 s"
  grep -q "demo '$first' spans 1e+300 s" "$W/$name.txt" || fail "$name: no message naming the demo and its span"
  grep -q "more than 1000000" "$W/$name.txt" || fail "$name: no message naming the limit"
  [ "$(cat "$out")" = keep ] || fail "$name changed its existing output file"
}
check train "$W/m.mfm" "$MF" train "$W/far.csv" -o "$W/m.mfm"
check transform "$W/o.csv" "$MF" transform "$W/far.csv" -o "$W/o.csv" --rate 30
# replay: refused before any DDS traffic (its pacing would overflow: no sleeps at all).
tools_help=$("$MF" --help 2>&1 || true)
if ! grep -qE "^ +replay " <<<"$tools_help"; then
  echo "far_stamp: ok (this motionflow is built without DDS: no replay to check)"
  exit 0
fi
rc=0
timeout 30 "$MF" replay "$W/far.csv" --domain 199 --loopback --wait 0 >"$W/replay.txt" 2>&1 || rc=$?
cat "$W/replay.txt"
[ "$rc" -ne 124 ] || fail "replay did not stop within 30 s"
[ "$rc" -ne 0 ] || fail "replay accepted a demo spanning 1e300 s"
grep -q "demo '$first' spans 1e+300 s" "$W/replay.txt" || fail "replay: no message naming the demo and its span"
grep -q "longer than 86400 s" "$W/replay.txt" || fail "replay: no message naming the limit"
rc=0
timeout 30 "$MF" replay "$FX/train.csv" --speed 1e-300 --domain 199 --loopback --wait 0 >"$W/replay_speed.txt" 2>&1 || rc=$?
[ "$rc" -ne 0 ] && [ "$rc" -ne 124 ] || fail "replay --speed 1e-300 was not refused at once"
grep -q "longer than 86400 s" "$W/replay_speed.txt" || fail "replay --speed 1e-300: no message naming the limit"
echo "far_stamp: ok"
