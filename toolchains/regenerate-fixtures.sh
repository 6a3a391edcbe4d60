#!/usr/bin/env bash
# Regenerates every fixture under fixtures/ (docs/fixtures.md). Usage, from anywhere:
#
#   bash toolchains/regenerate-fixtures.sh
#
# 1. builds the `motionflow` tool in build-fixtures/ (native Release, its own build directory,
#    -DMF_DETERMINISTIC=ON: no FMA contraction, no Eigen SIMD, and the core's own exp/log/sin/cos
#    once they replace libm's, so that the goldens are the bits every deterministic target computes);
# 2. fixtures/demos/{train,test}.csv          motionflow synth -o fixtures/demos --seed 1
# 3. fixtures/models/<arm>-sbc-double.mfm     motionflow train train.csv --arm <arm> (preset sbc, double)
#    fixtures/models/<arm>-sbc-float.mfm      ... --scalar float
#      for <arm> = baxter (the paper's reproduction) and manipulator-x (the customer's robot)
#    fixtures/models/manipulator-x-mcu-float.mfm  ... --preset mcu (float) from the first 4 demos
#                                             of each mode of train.csv (the MCU preset holds 16 demos)
# 4. fixtures/golden/<model>-recognition.csv  motionflow recognize <model> test.csv
#    (descriptor and most likely cluster of every test demo at 20/40/60/80/100% observation)
#    fixtures/golden/<model>-plans.csv        motionflow plan <model> test.csv --ratio 0.6 --seed 1
#    (every test demo observed to 60%, one plan from the rest posture: every q, ESS, statuses;
#    the model's trained reward weight, as on the controller)
#    fixtures/golden/<model>-plans-w1.csv     the same with --reward-weight 1 (the paper's: the
#    sampled, scored and weighted plan, where a trained weight of 0 gives the prior mean)
#    for every model above;
# 5. prints a summary (sha256 of every fixture, accuracy per ratio, plan statuses) and
#    `git status --short fixtures/`.
#
# Every step is deterministic: running the script twice changes nothing (the sha256 lines of two
# runs are identical). After a change of the core's arithmetic, rerunning it is all it takes.
# Environment: MF_FIXTURES_BUILD_DIR (default build-fixtures), MF_JOBS (2).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
BUILD="${MF_FIXTURES_BUILD_DIR:-$ROOT/build-fixtures}"
JOBS="${MF_JOBS:-2}"
T0=$SECONDS

echo "== build motionflow in ${BUILD#"$ROOT"/} (MF_DETERMINISTIC=ON)"
mkdir -p "$BUILD"
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMF_BUILD_TESTS=OFF -DMF_BUILD_DDS=OFF \
  -DMF_DETERMINISTIC=ON >"$BUILD/configure.log" 2>&1 || { cat "$BUILD/configure.log"; exit 1; }
cmake --build "$BUILD" -j "$JOBS" --target motionflow
MF="$BUILD/apps/motionflow/motionflow"
T_BUILD=$((SECONDS - T0))

DEMOS=fixtures/demos
MODELS=fixtures/models
GOLDEN=fixtures/golden
mkdir -p "$DEMOS" "$MODELS" "$GOLDEN"
# Every bundled model, in the order of the summary.
ALL_MODELS="baxter-sbc-double baxter-sbc-float manipulator-x-sbc-double manipulator-x-sbc-float manipulator-x-mcu-float"

echo "== demonstrations"
"$MF" synth -o "$DEMOS" --seed 1

echo "== models"
for arm in baxter manipulator-x; do
  for scalar in double float; do
    "$MF" train "$DEMOS/train.csv" -o "$MODELS/$arm-sbc-$scalar.mfm" --arm "$arm" --clusters 4 --preset sbc --scalar "$scalar" -q
  done
done
# The MCU preset holds at most 16 training demos (McuCapacity::kDemos): the first 4 demos of each
# mode, in file order (<mode>_01 .. <mode>_04). The subset file is an intermediate, kept in the
# build directory.
SUBSET="$BUILD/train-mcu-subset.csv"
awk -F, 'NR == 1 { print; next }
         $1 != prev { prev = $1; keep = (++seen[$2] <= 4) }
         keep { print }' "$DEMOS/train.csv" >"$SUBSET"
"$MF" train "$SUBSET" -o "$MODELS/manipulator-x-mcu-float.mfm" --arm manipulator-x --clusters 4 --preset mcu --scalar float -q
# The Baxter MCU model of earlier fixtures (mcu-float.mfm) is no longer made: nothing uses it.
rm -f "$MODELS/mcu-float.mfm"

echo "== goldens"
for m in $ALL_MODELS; do
  echo "-- $m"
  "$MF" recognize "$MODELS/$m.mfm" "$DEMOS/test.csv" --ratios 0.2,0.4,0.6,0.8,1.0 -o "$GOLDEN/$m-recognition.csv"
  "$MF" plan "$MODELS/$m.mfm" "$DEMOS/test.csv" --ratio 0.6 --seed 1 -o "$GOLDEN/$m-plans.csv"
  "$MF" plan "$MODELS/$m.mfm" "$DEMOS/test.csv" --ratio 0.6 --seed 1 --reward-weight 1 -o "$GOLDEN/$m-plans-w1.csv"
done

echo
echo "==================== fixtures ===================="
FILES=("$DEMOS/train.csv" "$DEMOS/test.csv")
for m in $ALL_MODELS; do FILES+=("$MODELS/$m.mfm"); done
for m in $ALL_MODELS; do FILES+=("$GOLDEN/$m-recognition.csv" "$GOLDEN/$m-plans.csv" "$GOLDEN/$m-plans-w1.csv"); done
for f in "${FILES[@]}"; do
  printf '%s  %9d bytes  %s\n' "$(sha256sum "$f" | cut -c1-16)" "$(stat -c %s "$f")" "$f"
done
echo "manipulator-x-mcu-float.mfm trained from $(($(cut -d, -f1 "$SUBSET" | uniq | wc -l) - 1)) demos (first 4 per mode)"
for m in $ALL_MODELS; do
  "$MF" inspect "$MODELS/$m.mfm" | sed -n '1,2p;4p'
done
echo "regenerated in $((SECONDS - T0)) s (build ${T_BUILD} s)"
echo "git status --short fixtures/:"
git -C "$ROOT" status --short fixtures/

# ---- families (docs/synth.md, "Families"): one command per family, seed 1, every other option the
# family's default. Byte-identical on every run (ctest synth_cli:family_<name>_{train,test}).
echo "== families"
for fam in interaction handover cooperation writing many handover_region; do
  "$MF" synth --family "$fam" -o "fixtures/families/$fam" --seed 1
done
for f in fixtures/families/*/train.csv fixtures/families/*/test.csv; do
  printf '%s  %9d bytes  %s\n' "$(sha256sum "$f" | cut -c1-16)" "$(stat -c %s "$f")" "$f"
done
git -C "$ROOT" status --short fixtures/families/
