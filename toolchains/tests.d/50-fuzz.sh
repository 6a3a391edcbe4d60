#!/usr/bin/env bash
# CI stage: libFuzzer targets (tests/fuzz, docs/fixtures.md "Fuzzing") for a bounded time.
#
#   toolchains/tests.d/50-fuzz.sh [NATIVE_BUILD_DIR]
#
# Configures a clang build in build-fuzz/ (ASan + UBSan + libFuzzer coverage on the core and the
# CSV reader), builds fuzz_model_load, fuzz_model_patch and fuzz_csv, makes seed corpora
# (nothing is committed: build-fuzz/seeds/): models of the fuzzing preset (FuzzCapacity, ~6 KiB)
# trained by `motionflow train --preset fuzz` (NATIVE_BUILD_DIR/apps/motionflow/motionflow, else
# built natively in build-fuzz/tools/), the MCU fixture and pieces of these, CSV pieces of
# fixtures/demos; then runs, with the dictionaries tests/fuzz/model.dict and csv.dict,
#   model-small  fuzz_model_load   fuzzing-preset and MCU seeds (<= 64 KiB)     2/3 of MF_FUZZ_SECONDS
#   model-sbc    fuzz_model_patch  edits of the sbc fixture models (2-4 MB)     1/3 of MF_FUZZ_SECONDS
#   csv          fuzz_csv          CSV seeds                                    MF_FUZZ_SECONDS
# prints the executions and executions per second of each run and exits non-zero on any finding
# (crash, sanitizer report, leak, timeout, non-finite output), leaving the input in
# build-fuzz/artifacts/. Stage time: the build, ~5 s of seeds, then 2 x MF_FUZZ_SECONDS of runs.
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
echo "== build fuzz_model_load fuzz_model_patch fuzz_csv"
if ! cmake --build "$BUILD" -j "$JOBS" --target fuzz_model_load fuzz_model_patch fuzz_csv; then
  echo "50-fuzz: build failed" >&2
  exit 1
fi
# The trainer makes the fuzzing-preset seeds: the native build's tool, else one built here.
MF=""
[ -n "${1:-}" ] && [ -x "$1/apps/motionflow/motionflow" ] && MF="$1/apps/motionflow/motionflow"
if [ -z "$MF" ]; then
  echo "== build the motionflow tool (native, for the seeds) in $BUILD/tools"
  if ! cmake -S "$ROOT" -B "$BUILD/tools" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMF_BUILD_TESTS=OFF -DMF_BUILD_DDS=OFF \
    >"$BUILD/tools-configure.log" 2>&1 || ! cmake --build "$BUILD/tools" -j "$JOBS" --target motionflow; then
    cat "$BUILD/tools-configure.log"
    echo "50-fuzz: cannot build the motionflow tool for the seeds" >&2
    exit 1
  fi
  MF="$BUILD/tools/apps/motionflow/motionflow"
fi
T_BUILD=$((SECONDS - T0))
FZ="$BUILD/tests/fuzz"
DICTS="$ROOT/tests/fuzz"

# ---- seed corpora, made fresh each run --------------------------------------------------------
SEEDS="$BUILD/seeds"
ART="$BUILD/artifacts"
rm -rf "$SEEDS" "$BUILD/work" "$ART"
mkdir -p "$SEEDS/model-small" "$SEEDS/model-sbc" "$SEEDS/csv" "$SEEDS/trained" "$ART"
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
DEMOS="$ROOT/fixtures/demos"
# Fuzzing-preset models (FuzzCapacity holds 4 demos, 2 clusters): the first 2 demos of two modes
# of train.csv, trained for each bundled arm, float and double, with and without planning.
echo "== fuzzing-preset seeds (motionflow train --preset fuzz)"
SUB="$SEEDS/trained/train-fuzz-subset.csv"
awk -F, 'NR == 1 { print; next }
         $1 != prev { prev = $1; keep = ($2 ~ /^(center_handover|right_swipe)$/ && ++seen[$2] <= 2) }
         keep { print }' "$DEMOS/train.csv" >"$SUB"
train_seed() {  # train_seed NAME ARGS...: a fuzzing-preset model into the small corpus
  local name="$1"
  shift
  if ! "$MF" train "$SUB" -o "$SEEDS/trained/$name.mfm" --clusters 2 --preset fuzz -q "$@" >"$SEEDS/trained/$name.log" 2>&1; then
    cat "$SEEDS/trained/$name.log"
    echo "50-fuzz: motionflow train --preset fuzz $* failed" >&2
    exit 1
  fi
  small_from "$SEEDS/trained/$name.mfm" "$name"
}
train_seed fuzz-baxter-float --arm baxter --scalar float
train_seed fuzz-baxter-double --arm baxter --scalar double
train_seed fuzz-cartesian-float --arm cartesian --scalar float
train_seed fuzz-mx-float --arm manipulator-x --scalar float
train_seed fuzz-recognition-float --no-planning --no-rest-gate --scalar float
ls -l "$SEEDS"/trained/*.mfm | awk '{ print "   " $5 " bytes  " $NF }'
[ -f "$MODELS/manipulator-x-mcu-float.mfm" ] && small_from "$MODELS/manipulator-x-mcu-float.mfm" mcu
# The sbc fixture models are fuzz_model_patch's bases (MF_FUZZ_BASE_MODELS); its seeds are edits:
# none (the base as is), and one each in the header, the section table, the counts, the params
# (rate: 1e300) and a cluster GP weight (alpha[0] of cluster 0: 1e38 as float).
SBC_BASES=""
for m in baxter-sbc-float baxter-sbc-double; do
  [ -f "$MODELS/$m.mfm" ] && SBC_BASES="$SBC_BASES${SBC_BASES:+:}$MODELS/$m.mfm"
  [ -f "$MODELS/$m.mfm" ] && small_from "$MODELS/$m.mfm" "$m"
done
printf '\x00' >"$SEEDS/model-sbc/float-as-is"
printf '\x01' >"$SEEDS/model-sbc/double-as-is"
printf '\x00\x00\x14\x00\x00\x00\x03\x15\x00\x00\x00' >"$SEEDS/model-sbc/float-section-count"
printf '\x01\x00\xa0\x00\x00\x00\x07\x00\x00\x00\x00\x00\x00\x00\x00' >"$SEEDS/model-sbc/double-table-offset"
printf '\x00\x01\x00\x00\x00\x00\x03\x11\x00\x00\x00' >"$SEEDS/model-sbc/float-clusters"
printf '\x01\x02\x00\x00\x00\x00\x07\x9c\x75\x00\x88\x3c\xe4\x37\x7e' >"$SEEDS/model-sbc/double-rate-1e300"
printf '\x00\x05\x00\x06\x00\x00\x03\x99\x76\x96\x7e' >"$SEEDS/model-sbc/float-gp-1e38"
[ -n "$(ls -A "$SEEDS/model-small")" ] || printf 'MFLOWMDL' >"$SEEDS/model-small/magic"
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
VALID=$(MF_FUZZ_VERBOSE=1 "$FZ/fuzz_model_load" "$SEEDS"/model-small/*-full "$MODELS"/baxter-sbc-*.mfm 2>&1 |
  awk '/^fuzz_model: seed/ { print "   " $0; if ($NF == "kOk") n++ } END { print "   " n + 0 " (seed, preset) pairs load" }')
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
  local rate
  rate=$(awk '/stat::average_exec_per_sec:/ { print $2 }' "$log" | tail -n 1)
  [ -n "$rate" ] || rate=$((execs / (secs > 0 ? secs : 1)))
  TOTAL_EXECS=$((TOTAL_EXECS + execs))
  if [ "$rc" -ne 0 ] || ls "$ART/$label-"* >/dev/null 2>&1; then
    FAILED=1
    SUMMARY+=("$(printf '%-12s FINDING  %10s execs %7s exec/s  exit %d  (see %s)' "$label" "$execs" "$rate" "$rc" "${log#"$ROOT"/}")")
    echo "---- $label: the finding (full log: $log)"
    grep -E '^fuzz_(model_load|csv):|ERROR:|SUMMARY:|runtime error|Test unit written' "$log" | head -n 20
    grep -E '^    #[0-9]+ .*\.(cpp|hpp):[0-9]+' "$log" | head -n 12
  else
    local cov
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1)
    SUMMARY+=("$(printf '%-12s ok       %10s execs %7s exec/s  %s, corpus %s inputs' "$label" "$execs" "$rate" "$cov" "$(ls "$work" | wc -l)")")
  fi
}

SECS_SBC=$((SECS / 3))
SECS_SMALL=$((SECS - SECS_SBC))
run_fuzzer model-small "$FZ/fuzz_model_load" "$SECS_SMALL" "$SEEDS/model-small" -max_len=65536 -dict="$DICTS/model.dict"
if [ -n "$SBC_BASES" ] && [ "$SECS_SBC" -gt 0 ]; then
  export MF_FUZZ_BASE_MODELS="$SBC_BASES"
  run_fuzzer model-sbc "$FZ/fuzz_model_patch" "$SECS_SBC" "$SEEDS/model-sbc" -max_len=256 \
    -dict="$DICTS/model.dict"
fi
run_fuzzer csv "$FZ/fuzz_csv" "$SECS" "$SEEDS/csv" -max_len=16384 -dict="$DICTS/csv.dict"

echo
echo "==================== fuzz summary ===================="
printf '%s\n' "${SUMMARY[@]}"
echo "total ${TOTAL_EXECS} executions; build ${T_BUILD} s, stage $((SECONDS - T0)) s"
if [ "$FAILED" -ne 0 ]; then
  echo "50-fuzz: FINDING (inputs in ${ART#"$ROOT"/})"
  exit 1
fi
echo "50-fuzz: no finding"
