#!/usr/bin/env bash
# CI stage: libFuzzer targets (tests/fuzz, docs/fixtures.md "Fuzzing") for a bounded time.
#
#   toolchains/tests.d/50-fuzz.sh [NATIVE_BUILD_DIR]     (the argument is not used)
#
# Configures a clang build in build-fuzz/ (ASan + UBSan + libFuzzer coverage on the core and the
# CSV reader), builds fuzz_model_load and fuzz_csv, makes seed corpora from fixtures/ (nothing is
# committed: build-fuzz/seeds/), runs
#   fuzz_model_load  MCU-sized seeds (<= 64 KiB)          2/3 of MF_FUZZ_SECONDS
#   fuzz_model_load  the sbc fixture models (1.6-3.3 MB)  1/3 of MF_FUZZ_SECONDS
#   fuzz_csv         CSV seeds                            MF_FUZZ_SECONDS
# prints the executions of each run and exits non-zero on any finding (crash, sanitizer report,
# leak, timeout, non-finite output), leaving the input in build-fuzz/artifacts/.
# Environment: MF_FUZZ_SECONDS (default 60), MF_JOBS (default 2), MF_FUZZ_BUILD_DIR.
set -uo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="${MF_FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
SECS="${MF_FUZZ_SECONDS:-60}"
JOBS="${MF_JOBS:-2}"
T0=$SECONDS

if ! command -v clang++ >/dev/null || ! command -v clang >/dev/null; then
  echo "50-fuzz: clang/clang++ not found (apt-get install clang)" >&2
  exit 1
fi
case "$SECS" in '' | *[!0-9]*) echo "50-fuzz: MF_FUZZ_SECONDS must be a whole number of seconds" >&2; exit 1 ;; esac

# Tests OFF: the top level then adds tests/fuzz alone (no Catch2 tree); only the fuzz targets are built.
echo "== configure $BUILD (clang, ASan + UBSan + libFuzzer)"
mkdir -p "$BUILD"
if ! CC=clang CXX=clang++ cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DMF_BUILD_FUZZ=ON -DMF_BUILD_TESTS=OFF -DMF_BUILD_APPS=OFF -DMF_BUILD_DDS=OFF -DMF_SANITIZE=ON \
  "-DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link" >"$BUILD/configure.log" 2>&1; then
  cat "$BUILD/configure.log"
  echo "50-fuzz: configure failed" >&2
  exit 1
fi
echo "== build fuzz_model_load fuzz_csv"
if ! cmake --build "$BUILD" -j "$JOBS" --target fuzz_model_load fuzz_csv; then
  echo "50-fuzz: build failed" >&2
  exit 1
fi
T_BUILD=$((SECONDS - T0))
FZ="$BUILD/tests/fuzz"

# ---- seed corpora, made fresh each run --------------------------------------------------------
SEEDS="$BUILD/seeds"
ART="$BUILD/artifacts"
rm -rf "$SEEDS" "$BUILD/work" "$ART"
mkdir -p "$SEEDS/model-small" "$SEEDS/model-sbc" "$SEEDS/csv" "$ART"
flip() {  # flip FILE OFFSET BYTE_VALUE -> writes one byte (the CRC is fixed up by the fuzzer)
  printf "$(printf '\\%03o' "$3")" | dd of="$1" bs=1 seek="$2" conv=notrunc status=none
}
small_from() {  # small_from MODEL PREFIX: truncations and single-field mutations of a model file
  local m="$1" p="$2" n
  n=$(stat -c %s "$m")
  head -c 128 "$m" >"$SEEDS/model-small/$p-header"
  head -c 1024 "$m" >"$SEEDS/model-small/$p-table"
  [ $((n / 2)) -le 65536 ] && head -c $((n / 2)) "$m" >"$SEEDS/model-small/$p-half"
  if [ "$n" -le 65536 ]; then
    cp "$m" "$SEEDS/model-small/$p-full"
    cp "$m" "$SEEDS/model-small/$p-version" && flip "$SEEDS/model-small/$p-version" 8 2
    cp "$m" "$SEEDS/model-small/$p-scalar" && flip "$SEEDS/model-small/$p-scalar" 12 8
    cp "$m" "$SEEDS/model-small/$p-capacity" && flip "$SEEDS/model-small/$p-capacity" 48 3
    cp "$m" "$SEEDS/model-small/$p-sections" && flip "$SEEDS/model-small/$p-sections" 20 40
  fi
}
MODELS="$ROOT/fixtures/models"
[ -f "$MODELS/mcu-float.mfm" ] && small_from "$MODELS/mcu-float.mfm" mcu
for m in baxter-sbc-float baxter-sbc-double; do
  if [ -f "$MODELS/$m.mfm" ]; then
    small_from "$MODELS/$m.mfm" "$m"
    cp "$MODELS/$m.mfm" "$SEEDS/model-sbc/$m"
  fi
done
[ -n "$(ls -A "$SEEDS/model-small")" ] || printf 'MFLOWMDL' >"$SEEDS/model-small/magic"
DEMOS="$ROOT/fixtures/demos"
if [ -f "$DEMOS/test.csv" ]; then
  head -n 40 "$DEMOS/test.csv" >"$SEEDS/csv/head40.csv"
  awk -F, 'NR == 1 || $1 ~ /_11$/' "$DEMOS/test.csv" >"$SEEDS/csv/one-per-mode.csv"
  cut -d, -f1-6 "$DEMOS/test.csv" | head -n 60 >"$SEEDS/csv/no-robot.csv"
  cut -d, -f1,3-9 "$DEMOS/test.csv" | head -n 60 >"$SEEDS/csv/no-label.csv"
fi
printf 'demo,label,t,hx,hy,hz,rx,ry,rz\r\na,x,0,1,2,3,4,5,6\r\na,x,0.1,1,2,3,4,5,6\r\n' >"$SEEDS/csv/crlf.csv"
printf '\xef\xbb\xbf"demo","t",hx,hy,hz\n"a,""b""",0,1e-3,-2,3\n"a,""b""",1,nan,inf,0x1p3\n\nb,2,1,1,1\n' >"$SEEDS/csv/quoted.csv"
printf 't,hz,hy,hx,demo,extra\n0,1,2,3,d,\n1,1,2,3,d,z\n' >"$SEEDS/csv/reordered.csv"

# Do the seed models validate with this build's loader? (Stale fixtures after a format change
# still fuzz the checks, but no longer reach the recognizer and planner: regenerate them.)
echo "== seed models"
VALID=$(MF_FUZZ_VERBOSE=1 "$FZ/fuzz_model_load" "$SEEDS"/model-small/*-full "$SEEDS"/model-sbc/* 2>&1 |
  awk '/^fuzz_model_load: seed/ { print "   " $0; if ($NF == "kOk") n++ } END { print "   " n + 0 " (seed, preset) pairs load" }')
echo "$VALID"
case "$VALID" in *" 0 (seed, preset) pairs load"*)
  echo "50-fuzz: no seed model validates (stale fixtures? run toolchains/regenerate-fixtures.sh):" \
    "the recognizer and planner paths would not be fuzzed" >&2
  exit 1 ;;
esac

# ---- runs --------------------------------------------------------------------------------------
TOTAL_EXECS=0
FAILED=0
SUMMARY=()
run_fuzzer() {  # run_fuzzer LABEL BINARY SECONDS SEED_DIR [libFuzzer options...]
  local label="$1" bin="$2" secs="$3" seeds="$4" work log rc execs
  shift 4
  work="$BUILD/work/$label"
  log="$BUILD/$label.log"
  mkdir -p "$work"
  echo "== $label: $(basename "$bin") for ${secs} s, seeds $(ls "$seeds" | wc -l) in ${seeds#"$ROOT"/}"
  "$bin" "$work" "$seeds" -max_total_time="$secs" -timeout=60 -rss_limit_mb=4096 -print_final_stats=1 \
    -artifact_prefix="$ART/$label-" "$@" >"$log" 2>&1
  rc=$?
  execs=$(awk '/stat::number_of_executed_units:/ { print $2 }' "$log" | tail -n 1)
  [ -n "$execs" ] || execs=$(sed -n 's/^Done \([0-9]*\) runs.*/\1/p' "$log" | tail -n 1)
  [ -n "$execs" ] || execs=0
  TOTAL_EXECS=$((TOTAL_EXECS + execs))
  if [ "$rc" -ne 0 ] || ls "$ART/$label-"* >/dev/null 2>&1; then
    FAILED=1
    SUMMARY+=("$(printf '%-22s FINDING  %10s execs  exit %d  (see %s)' "$label" "$execs" "$rc" "${log#"$ROOT"/}")")
    echo "---- $label: the finding (full log: $log)"
    grep -E '^fuzz_(model_load|csv):|ERROR:|SUMMARY:|runtime error|Test unit written' "$log" | head -n 20
    grep -E '^    #[0-9]+ .*\.(cpp|hpp):[0-9]+' "$log" | head -n 12
  else
    local cov
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1)
    SUMMARY+=("$(printf '%-22s ok       %10s execs  %s, corpus %s inputs' "$label" "$execs" "$cov" "$(ls "$work" | wc -l)")")
  fi
}

SECS_SBC=$((SECS / 3))
SECS_SMALL=$((SECS - SECS_SBC))
run_fuzzer model-small "$FZ/fuzz_model_load" "$SECS_SMALL" "$SEEDS/model-small" -max_len=65536
if [ -n "$(ls -A "$SEEDS/model-sbc")" ] && [ "$SECS_SBC" -gt 0 ]; then
  run_fuzzer model-sbc "$FZ/fuzz_model_load" "$SECS_SBC" "$SEEDS/model-sbc" -max_len=4194304 -len_control=0
fi
run_fuzzer csv "$FZ/fuzz_csv" "$SECS" "$SEEDS/csv" -max_len=16384

echo
echo "==================== fuzz summary ===================="
printf '%s\n' "${SUMMARY[@]}"
echo "total ${TOTAL_EXECS} executions; build ${T_BUILD} s, stage $((SECONDS - T0)) s"
if [ "$FAILED" -ne 0 ]; then
  echo "50-fuzz: FINDING (inputs in ${ART#"$ROOT"/})"
  exit 1
fi
echo "50-fuzz: no finding"
