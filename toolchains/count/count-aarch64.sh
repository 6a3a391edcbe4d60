#!/bin/sh
# Instruction counts of motionflow-count's regions on aarch64 under qemu-user (no PMU, no valgrind
# for aarch64 guests, no TCG plugins in Debian's QEMU 7.2). QEMU runs the static aarch64 binary
# with -singlestep (one guest instruction per translation block) and -d exec,nochain (one log line
# per executed block, blocks not chained, so every execution is logged): a log line is one
# executed instruction. The log is streamed through awk (never stored), which counts the lines
# after each execution of mf_count_begin (its `ret`) up to the entry of mf_count_end (their
# addresses from nm): the region's instructions including the call of mf_count_end; the figures
# printed subtract that 1 (an empty region reads 0).
#
#   toolchains/count/count-aarch64.sh BINARY calib N      check: the hand-written loop reads 2 N + 1
#                                                         and the empty region 0; exit 1 if not
#   toolchains/count/count-aarch64.sh BINARY update [--float] [--model F] [--demos F] [--pushes N]
#   toolchains/count/count-aarch64.sh BINARY replan [--float] [--model F] [--demos F]
#
# BINARY: apps/bench/motionflow-count of an aarch64 build (cmake --preset aarch64; it is linked
# statically there). update prints regions, median, max, min and mean per recognizer update;
# replan the one replan's count. MF_COUNT_REGIONS=FILE: also write every region's count there (one
# a line; two runs compared line by line show the counts are repeatable). Speed: about 2 M guest instructions per second (one replan at
# w_R = 1 takes about a minute). Needs qemu-aarch64, aarch64-linux-gnu-nm, awk; with a host cc,
# no_fflush.c is preloaded into QEMU (5x faster: QEMU otherwise writes its log line by line).
set -eu
[ $# -ge 2 ] || { sed -n '11,14p' "$0" | sed 's/^#   //' >&2; exit 2; }
bin=$1; shift
what=$1
here=$(cd "$(dirname "$0")" && pwd)
for tool in qemu-aarch64 aarch64-linux-gnu-nm awk; do
  command -v $tool >/dev/null || { echo "count-aarch64.sh: $tool not found" >&2; exit 77; }
done
[ -x "$bin" ] || { echo "count-aarch64.sh: $bin: not an executable" >&2; exit 2; }
addr() {
  a=$(aarch64-linux-gnu-nm "$bin" | awk -v s="$1" '$3 == s { print $1 }')
  [ -n "$a" ] || { echo "count-aarch64.sh: $bin has no symbol $1 (not a motionflow-count binary?)" >&2; exit 2; }
  printf '%016x' "0x$a"
}
begin=$(addr mf_count_begin)
end=$(addr mf_count_end)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
preload=
if command -v cc >/dev/null && cc -O2 -shared -fPIC -o "$tmp/no_fflush.so" "$here/no_fflush.c" -ldl 2>/dev/null; then
  preload=$tmp/no_fflush.so
fi
# QEMU's log goes to fd 3 (the pipe), the program's own output to $tmp/out.
LD_PRELOAD=$preload qemu-aarch64 -singlestep -d exec,nochain -D /dev/fd/3 "$bin" "$@" 3>&1 >"$tmp/out" \
  | awk -F/ -v B="$begin" -v E="$end" '
      /^Trace / { pc = $2 ""
                  if (on) { if (pc == E) { print n - 1; on = 0 } else n++ }
                  else if (pc == B) { on = 1; n = 0 } }' >"$tmp/counts"
cat "$tmp/out"
[ -z "${MF_COUNT_REGIONS:-}" ] || cp "$tmp/counts" "$MF_COUNT_REGIONS"  # every region's count, one a line
regions=$(wc -l <"$tmp/counts")
case $what in
  calib)
    n=$2
    want="$((2 * n + 1)) 0"
    got=$(tr '\n' ' ' <"$tmp/counts" | sed 's/ $//')
    echo "calibration: loop of N = $n reads $got (want $want: mov + N x (subs + b.ne); the empty region 0)"
    [ "$got" = "$want" ] || { echo "count-aarch64.sh: calibration FAILED" >&2; exit 1; } ;;
  update)
    sort -n "$tmp/counts" | awk '{ v[NR] = $1; s += $1 } END {
      printf "recognizer update: %d regions, median %d, max %d, min %d, mean %.0f instructions\n", NR, v[int((NR + 1) / 2)], v[NR], v[1], s / NR }' ;;
  *)
    [ "$regions" -eq 1 ] || { echo "count-aarch64.sh: expected one region, got $regions" >&2; exit 1; }
    echo "$what: $(cat "$tmp/counts") instructions" ;;
esac
