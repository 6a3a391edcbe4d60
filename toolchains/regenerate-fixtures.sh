#!/usr/bin/env bash
# Regenerates every fixture under fixtures/ (docs/fixtures.md). Usage, from anywhere:
#
#   bash toolchains/regenerate-fixtures.sh
#
# 1. builds the `motionflow` tool in build-fixtures/ (native Release, its own build directory);
# 2. fixtures/demos/{train,test}.csv       motionflow synth -o fixtures/demos --seed 1
# 3. fixtures/models/baxter-sbc-double.mfm motionflow train train.csv --arm baxter (preset sbc, double)
#    fixtures/models/baxter-sbc-float.mfm  ... --scalar float
#    fixtures/models/mcu-float.mfm         ... --preset mcu (float) from the first 4 demos of each
#                                          mode of train.csv (the MCU preset holds 16 demos)
# 4. fixtures/golden/<model>-recognition.csv  motionflow recognize <sbc model> test.csv
#    (descriptor and most likely cluster of every test demo at 20/40/60/80/100% observation)
# 5. prints a summary (sha256 of every fixture, accuracy per ratio) and `git status --short fixtures/`.
#
# Every step is deterministic: running the script twice changes nothing (the sha256 lines of two
# runs are identical). Environment: MF_FIXTURES_BUILD_DIR (default build-fixtures), MF_JOBS (2).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
BUILD="${MF_FIXTURES_BUILD_DIR:-$ROOT/build-fixtures}"
JOBS="${MF_JOBS:-2}"
T0=$SECONDS

echo "== build motionflow in ${BUILD#"$ROOT"/}"
mkdir -p "$BUILD"
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMF_BUILD_TESTS=OFF -DMF_BUILD_DDS=OFF >"$BUILD/configure.log" 2>&1 ||
  { cat "$BUILD/configure.log"; exit 1; }
cmake --build "$BUILD" -j "$JOBS" --target motionflow
MF="$BUILD/apps/motionflow/motionflow"
T_BUILD=$((SECONDS - T0))

DEMOS=fixtures/demos
MODELS=fixtures/models
GOLDEN=fixtures/golden
mkdir -p "$DEMOS" "$MODELS" "$GOLDEN"

echo "== demonstrations"
"$MF" synth -o "$DEMOS" --seed 1

echo "== models"
"$MF" train "$DEMOS/train.csv" -o "$MODELS/baxter-sbc-double.mfm" --arm baxter --clusters 4 --preset sbc --scalar double -q
"$MF" train "$DEMOS/train.csv" -o "$MODELS/baxter-sbc-float.mfm" --arm baxter --clusters 4 --preset sbc --scalar float -q
# The MCU preset holds at most 16 training demos (McuCapacity::kDemos): the first 4 demos of each
# mode, in file order (<mode>_01 .. <mode>_04). The subset file is an intermediate, kept in the
# build directory.
SUBSET="$BUILD/train-mcu-subset.csv"
awk -F, 'NR == 1 { print; next }
         $1 != prev { prev = $1; keep = (++seen[$2] <= 4) }
         keep { print }' "$DEMOS/train.csv" >"$SUBSET"
"$MF" train "$SUBSET" -o "$MODELS/mcu-float.mfm" --arm baxter --clusters 4 --preset mcu --scalar float -q

echo "== goldens"
for m in baxter-sbc-double baxter-sbc-float; do
  "$MF" recognize "$MODELS/$m.mfm" "$DEMOS/test.csv" --ratios 0.2,0.4,0.6,0.8,1.0 -o "$GOLDEN/$m-recognition.csv"
done

echo
echo "==================== fixtures ===================="
for f in "$DEMOS/train.csv" "$DEMOS/test.csv" "$MODELS"/baxter-sbc-double.mfm "$MODELS"/baxter-sbc-float.mfm \
  "$MODELS"/mcu-float.mfm "$GOLDEN"/baxter-sbc-double-recognition.csv "$GOLDEN"/baxter-sbc-float-recognition.csv; do
  printf '%s  %9d bytes  %s\n' "$(sha256sum "$f" | cut -c1-16)" "$(stat -c %s "$f")" "$f"
done
echo "mcu-float.mfm trained from $(($(cut -d, -f1 "$SUBSET" | uniq | wc -l) - 1)) demos (first 4 per mode)"
for m in baxter-sbc-double baxter-sbc-float mcu-float; do
  "$MF" inspect "$MODELS/$m.mfm" | sed -n '1,2p;4p'
done
echo "regenerated in $((SECONDS - T0)) s (build ${T_BUILD} s)"
echo "git status --short fixtures/:"
git -C "$ROOT" status --short fixtures/

# ---- families (docs/synth.md, "Families"): one command per family, seed 1, every other option the
# family's default. Byte-identical on every run (ctest synth_cli:family_<name>_{train,test}).
echo "== families"
for fam in interaction handover cooperation writing many; do
  "$MF" synth --family "$fam" -o "fixtures/families/$fam" --seed 1
done
for f in fixtures/families/*/train.csv fixtures/families/*/test.csv; do
  printf '%s  %9d bytes  %s\n' "$(sha256sum "$f" | cut -c1-16)" "$(stat -c %s "$f")" "$f"
done
git -C "$ROOT" status --short fixtures/families/
