#!/usr/bin/env bash
# motionflow: set up, build and run every test on every target. This is the CI entry point
# (.ci/run execs it). Usage, from anywhere:
#
#   bash toolchains/run-tests.sh
#
# Stages, in order (each one uses the CMake preset of the same name, see CMakePresets.json):
#   setup     toolchains/setup.sh (Debian packages; idempotent)
#   ci        native Release, -DMF_WERROR=ON, build-release/       ctest
#   asan      native RelWithDebInfo, ASan + UBSan, build-asan/     ctest (any finding fails)
#   aarch64   cross aarch64-linux-gnu, core + tests, build-aarch64/   ctest under qemu-aarch64
#   armhf     cross arm-linux-gnueabihf, core + tests, build-armhf/   ctest under qemu-arm
#   mcu       bare-metal Cortex-M7 image, build-mcu/      ctest runs it under qemu-system-arm
#   hooks     every executable toolchains/tests.d/*.sh, sorted, with $1 = build-release/
# then a per-target summary; its very last line is "N passed, M failed" over all targets.
#
# The first failure stops the run (exit 1) after printing the summary of what ran.
# Environment knobs (all optional):
#   MF_TARGETS="ci asan aarch64 armhf mcu"  run only these built-in targets (in this order)
#   MF_KEEP_GOING=1     do not stop at the first failing target; still exit 1 at the end
#   MF_SKIP_HOOKS=1     do not run toolchains/tests.d/*.sh
#   MF_CLEAN=1          delete each target's build directory before configuring it
#   MF_SKIP_SETUP=1     do not run toolchains/setup.sh
#   MF_CCACHE=0         compile without the cache (default: ccache in MF_CCACHE_DIR,
#                       ~/.cache/motionflow-ccache; build directories made before keep their launcher)
set -uo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

ALL_TARGETS=(ci asan aarch64 armhf mcu)
read -r -a TARGETS <<<"${MF_TARGETS:-${ALL_TARGETS[*]}}"
KEEP_GOING="${MF_KEEP_GOING:-0}"
LOG_DIR="$ROOT/build-logs"
mkdir -p "$LOG_DIR"

declare -A DIR=([ci]=build-release [asan]=build-asan [aarch64]=build-aarch64 [armhf]=build-armhf [mcu]=build-mcu)
declare -A DESC=(
  [ci]="native Release -Werror"
  [asan]="native ASan+UBSan"
  [aarch64]="aarch64 (qemu-aarch64)"
  [armhf]="armhf (qemu-arm)"
  [mcu]="Cortex-M7 (qemu mps2-an500)"
)

# Summary rows, in run order.
S_NAME=() S_RESULT=() S_PASS=() S_FAIL=() S_TBUILD=() S_TTEST=() S_CPU=() S_LINE=()
TOTAL_PASS=0
TOTAL_FAIL=0
ANY_FAIL=0
MCU_SIZE=""
T_START=$SECONDS
T_SETUP=0

add_row() {  # name result passed failed build_s test_s cpu_s ctest_line
  S_NAME+=("$1") S_RESULT+=("$2") S_PASS+=("$3") S_FAIL+=("$4") S_TBUILD+=("$5") S_TTEST+=("$6") S_CPU+=("$7") S_LINE+=("$8")
  TOTAL_PASS=$((TOTAL_PASS + $3))
  TOTAL_FAIL=$((TOTAL_FAIL + $4))
  [ "$2" = PASS ] || ANY_FAIL=1
}

print_summary() {
  local i
  echo
  echo "==================== motionflow test summary ===================="
  printf '%-38s %-6s %6s %6s %8s %7s %7s\n' "target" "result" "passed" "failed" "build[s]" "test[s]" "cpu[s]"
  for i in "${!S_NAME[@]}"; do
    printf '%-38s %-6s %6s %6s %8s %7s %7s\n' "${S_NAME[$i]}" "${S_RESULT[$i]}" "${S_PASS[$i]}" "${S_FAIL[$i]}" \
      "${S_TBUILD[$i]}" "${S_TTEST[$i]}" "${S_CPU[$i]}"
    [ -n "${S_LINE[$i]}" ] && echo "    ${S_LINE[$i]}"
  done
  [ -n "$MCU_SIZE" ] && echo "Cortex-M7 image mf_mcu_demo.elf: $MCU_SIZE"
  cpu_since 0
  echo "wall: setup ${T_SETUP} s, total $((SECONDS - T_START)) s; cpu (user+sys): ${DCPU} s; logs in build-logs/"
  if [ -n "${CMAKE_CXX_COMPILER_LAUNCHER:-}" ]; then
    echo "compilation cache $CCACHE_DIR: $(ccache --print-stats 2>/dev/null | awk -F'\t' '
      $1 == "direct_cache_hit" || $1 == "preprocessed_cache_hit" { h += $2 }
      $1 == "cache_miss" { m = $2 } END { printf "%d hits, %d misses", h, m }')"
  fi
  echo "$TOTAL_PASS passed, $TOTAL_FAIL failed"
}

finish() {
  print_summary
  if [ "$ANY_FAIL" -ne 0 ] || [ "$TOTAL_FAIL" -ne 0 ]; then exit 1; fi
  exit 0
}

# Stop now (or go on with MF_KEEP_GOING=1) after a failed stage.
failed_stage() {
  if [ "$KEEP_GOING" != 1 ]; then
    echo "run-tests: stopping after the first failure (MF_KEEP_GOING=1 runs everything)" >&2
    finish
  fi
}

# Sum the ctest result lines ("100% tests passed, 0 tests failed out of 12") in a log.
# Prints "passed failed line" (line = the last such line); nothing if there is none.
ctest_counts() {
  grep -E '[0-9]+% tests passed, [0-9]+ tests? failed out of [0-9]+' "$1" |
    sed -E 's/^.*% tests passed, ([0-9]+) tests? failed out of ([0-9]+).*$/\1 \2 &/' |
    awk '{ f += $1; t += $2; n++; $1 = ""; $2 = ""; line = $0 }
         END { if (n) { sub(/^[ \t]+/, "", line); print t - f, f, line } }'
}

# Sets CPU to the CPU seconds (user + sys) used so far by finished child processes; unlike wall
# time this does not depend on how busy the machine is. (`times` must run in this shell, not in
# a $(...) subshell, whose counters start at zero.)
cpu_now() {
  times >"$LOG_DIR/.times"
  CPU=$(awk 'NR == 2 { split($1, u, /[ms]/); split($2, k, /[ms]/); printf "%d", u[1] * 60 + u[2] + k[1] * 60 + k[2] }' "$LOG_DIR/.times")
}
# Sets DCPU to the CPU seconds since the mark $1.
cpu_since() { cpu_now; DCPU=$((CPU - $1)); }

banner() { printf '\n======== %s ========\n' "$*"; }

# Sets P, F and LINE from a stage's log and exit status $2: the ctest result line's counts (a
# non-zero exit without a failed test counts one failure); without such a line, one test that
# passed or failed by the exit status if $3 is 1 (hooks), else one failure (ctest said nothing).
stage_counts() {
  local counts
  counts="$(ctest_counts "$1")"
  if [ -n "$counts" ]; then
    read -r P F LINE <<<"$counts"
    if [ "$2" -ne 0 ] && [ "$F" -eq 0 ]; then F=1; fi
  elif [ "$3" = 1 ]; then
    if [ "$2" -eq 0 ]; then P=1 F=0; else P=0 F=1; fi
    LINE="exit $2"
  else
    P=0 F=1 LINE="ctest printed no result line (exit $2)"
  fi
}

# Adds a finished stage's summary row (PASS if its exit status $2 is 0, with P and F) and stops
# the run on a failure unless MF_KEEP_GOING. Args: name, rc, build s, test s, CPU mark, line.
record() {
  cpu_since "$5"
  if [ "$2" -eq 0 ]; then
    add_row "$1" PASS "$P" "$F" "$3" "$4" "$DCPU" "$6"
  else
    add_row "$1" FAIL "$P" "$F" "$3" "$4" "$DCPU" "$6"
    failed_stage
  fi
}

run_target() {
  local t="$1" dir="${DIR[$1]}" log="$LOG_DIR/$1.log" t0 t1 c0 rc
  banner "$t: ${DESC[$t]} -> $dir"
  [ "${MF_CLEAN:-0}" = 1 ] && rm -rf "${ROOT:?}/$dir"
  : >"$log"
  t0=$SECONDS
  cpu_now; c0=$CPU
  if ! { cmake --preset "$t" && cmake --build --preset "$t"; } 2>&1 | tee -a "$log"; then
    cpu_since "$c0"
    add_row "$t: ${DESC[$t]}" FAIL 0 1 $((SECONDS - t0)) - "$DCPU" "configure/build failed (see build-logs/$t.log)"
    failed_stage
    return
  fi
  t1=$SECONDS
  ctest --preset "$t" 2>&1 | tee "$LOG_DIR/$t.ctest.log"
  rc=${PIPESTATUS[0]}
  cat "$LOG_DIR/$t.ctest.log" >>"$log"
  stage_counts "$LOG_DIR/$t.ctest.log" "$rc" 0
  if [ "$t" = mcu ] && [ -f "$dir/toolchains/mcu/mf_mcu_demo.elf" ]; then
    local sz
    sz="$(arm-none-eabi-size "$dir/toolchains/mcu/mf_mcu_demo.elf" | awk 'NR == 2 { printf "text %d, data %d, bss %d bytes (flash %d, static RAM %d)", $1, $2, $3, $1 + $2, $2 + $3 }')"
    MCU_SIZE="$sz"
    echo "Cortex-M7 image size: $sz"
  fi
  record "$t: ${DESC[$t]}" "$rc" $((t1 - t0)) $((SECONDS - t1)) "$c0" "$LINE"
}

# A hook passes or fails by its exit status. If it prints ctest result lines, their counts are
# used; otherwise it counts as one test.
run_hook() {
  local h="$1" name log t0 c0 rc
  name="tests.d/$(basename "$h")"
  log="$LOG_DIR/hook-$(basename "$h" .sh).log"
  banner "$name $ROOT/${DIR[ci]}"
  t0=$SECONDS
  cpu_now; c0=$CPU
  bash "$h" "$ROOT/${DIR[ci]}" 2>&1 | tee "$log"
  rc=${PIPESTATUS[0]}
  stage_counts "$log" "$rc" 1
  [ "$rc" -eq 0 ] || LINE="$LINE (see build-logs/$(basename "$log"))"
  record "$name" "$rc" - $((SECONDS - t0)) "$c0" "$LINE"
}

# ---- setup -----------------------------------------------------------------------------------
if [ "${MF_SKIP_SETUP:-0}" != 1 ]; then
  banner "setup: toolchains/setup.sh"
  if ! bash "$ROOT/toolchains/setup.sh"; then
    add_row setup FAIL 0 1 $((SECONDS - T_START)) - - "toolchains/setup.sh failed"
    finish
  fi
fi
T_SETUP=$((SECONDS - T_START))

# Hooks (and the tools they call) see these.
export MF_SOURCE_DIR="$ROOT"
export MF_BUILD_DIR="$ROOT/${DIR[ci]}"        # native Release build, also passed as $1
export MF_ASAN_BUILD_DIR="$ROOT/${DIR[asan]}"
export MF_JOBS=2
export CMAKE_BUILD_PARALLEL_LEVEL=2

# Compilation cache, outside the checkout (a fresh clone reuses what an earlier run compiled):
# every stage's first configure takes ccache as its compiler launcher (CMake reads these
# variables when a build directory is created). Paths are relative to the checkout, so a clone
# at another path hits too. MF_CCACHE=0, no ccache or no writable cache directory: no cache.
MF_CCACHE_DIR="${MF_CCACHE_DIR:-${XDG_CACHE_HOME:-${HOME:-/tmp}/.cache}/motionflow-ccache}"
if [ "${MF_CCACHE:-1}" = 1 ] && command -v ccache >/dev/null && mkdir -p "$MF_CCACHE_DIR" 2>/dev/null &&
  [ -w "$MF_CCACHE_DIR" ]; then
  export CCACHE_DIR="$MF_CCACHE_DIR"
  export CCACHE_BASEDIR="$ROOT" CCACHE_NOHASHDIR=1 CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-4G}"
  export CMAKE_C_COMPILER_LAUNCHER=ccache CMAKE_CXX_COMPILER_LAUNCHER=ccache
  ccache --zero-stats >/dev/null
else
  echo "run-tests: compiling without a cache (MF_CCACHE=${MF_CCACHE:-1}, $MF_CCACHE_DIR)"
fi

for t in "${TARGETS[@]}"; do
  if [ -z "${DIR[$t]+x}" ]; then
    echo "run-tests: unknown target '$t' (known: ${ALL_TARGETS[*]})" >&2
    add_row "$t" FAIL 0 1 - - - "unknown target"
    failed_stage
    continue
  fi
  run_target "$t"
done

# ---- later stages: toolchains/tests.d/*.sh -----------------------------------------------------
if [ "${MF_SKIP_HOOKS:-0}" != 1 ]; then
  shopt -s nullglob
  hooks=("$ROOT"/toolchains/tests.d/*.sh)
  shopt -u nullglob
  # Glob order is already sorted by the C collation; make it explicit and locale-independent.
  mapfile -t hooks < <(printf '%s\n' "${hooks[@]}" | LC_ALL=C sort)
  for h in "${hooks[@]}"; do
    [ -n "$h" ] || continue
    run_hook "$h"
  done
fi

finish
