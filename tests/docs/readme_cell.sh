#!/usr/bin/env bash
# The README's node, record and replay lines, run as they are written there.
#
# 1. Cuts the block between `<!-- readme-cell: begin -->` and `<!-- readme-cell: end -->` out of
#    README.md (fence lines dropped, nothing else changed).
# 2. Checks that the README's set-up command (toolchains/run-main.sh) builds every executable the
#    block names (build/apps/<dir>/<name>: <name> must be one of run-main.sh's --target names), so
#    that "run-main.sh, then these lines" cannot fail with "No such file or directory".
# 3. Runs the block with bash in a fresh directory that looks like the checkout after the set-up:
#    build -> BUILD_DIR (the tested build), fixtures and port -> the sources. CYCLONEDDS_URI is the
#    block's own (loopback only). Bounded: 90 s, then everything is killed and the test fails.
# 4. Checks what the lines promise: the node booted and printed its summary, the recorder wrote
#    intentions (one per replayed sample at most) and statuses, and the replay sent its samples.
# Usage: readme_cell.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
BUILD="$1" SRC="$2" W="$3"
fail() { echo "readme_cell: $*" >&2; exit 1; }

begin='<!-- readme-cell: begin -->' end='<!-- readme-cell: end -->'
[ "$(grep -cxF "$begin" "$SRC/README.md")" = 1 ] && [ "$(grep -cxF "$end" "$SRC/README.md")" = 1 ] ||
  fail "README.md must hold exactly one '$begin' and one '$end' line"
rm -rf "$W" && mkdir -p "$W"
awk -v b="$begin" -v e="$end" '$0 == e { f = 0 } f && !/^```/ { print } $0 == b { f = 1 }' "$SRC/README.md" >"$W/cell.sh"
[ -s "$W/cell.sh" ] || fail "no lines between the README markers"

# 2. The executables the block names, against the targets run-main.sh builds.
targets="$(sed -n 's/^cmake --build --preset default.*--target \(.*\)$/\1/p' "$SRC/toolchains/run-main.sh")"
[ -n "$targets" ] || fail "toolchains/run-main.sh: no 'cmake --build --preset default ... --target ...' line"
exes="$(grep -o 'build/apps/[A-Za-z0-9_./-]*' "$W/cell.sh" | sort -u)"
[ -n "$exes" ] || fail "the README block names no build/apps/... executable"
for e in $exes; do
  name="$(basename "$e")"
  case " $targets " in
    *" $name "*) ;;
    *) fail "README runs $e, but toolchains/run-main.sh builds only: $targets" ;;
  esac
  [ -x "$BUILD/${e#build/}" ] || fail "$e: not built in $BUILD"
done

# 3. Run it.
ln -s "$BUILD" "$W/build"
ln -s "$SRC/fixtures" "$W/fixtures"
ln -s "$SRC/port" "$W/port"
rc=0
(cd "$W" && timeout -k 5 90 bash -e cell.sh) >"$W/cell.log" 2>&1 || rc=$?
cat "$W/cell.log"
[ "$rc" = 0 ] || fail "the README lines exited $rc (log above)"

# 4. What they promise.
grep -q '^motionflow-node: ready: ' "$W/cell.log" || fail "the node did not print 'ready'"
grep -q '^motionflow-node: summary ' "$W/cell.log" || fail "the node printed no summary"
grep -q '^motionflow replay: sent [1-9]' "$W/cell.log" || fail "the replay sent nothing"
sent="$(sed -n 's/^motionflow replay: sent \([0-9]*\) samples.*/\1/p' "$W/cell.log")"
intentions=$(($(wc -l <"$W/run/intentions.csv") - 1))
statuses=$(($(wc -l <"$W/run/status.csv") - 1))
echo "readme_cell: replay sent $sent samples; recorded $intentions intentions, $statuses statuses"
[ "$intentions" -ge 1 ] && [ "$intentions" -le "$sent" ] || fail "recorded $intentions intentions for $sent samples"
[ "$statuses" -ge 1 ] || fail "recorded no status"
echo "readme_cell: ok"
