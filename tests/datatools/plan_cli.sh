#!/usr/bin/env bash
# `motionflow plan` (docs/fixtures.md, "Plan goldens"): one plan per demo, a header and T rows per
# demo with every value at round-trip precision; stdout and -o give the same bytes; bad arguments
# (ratio outside (0, 1] or not a number, a seed that is not a uint64, a reward weight above 1 or
# not finite, a model without planning
# sections, a missing model) are refused naming what is wrong; a refused run leaves an existing
# output file as it was.
# Usage: plan_cli.sh MOTIONFLOW FIXTURE_DEMOS_DIR WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
MODELS="$FX/../models"
MCU="$MODELS/manipulator-x-mcu-float.mfm"

# --- the mcu model (T = 20 steps, 7 joints, float: %.9g) over the 40 test demos.
"$MF" plan "$MCU" "$FX/test.csv" -o "$W/plans.csv" >"$W/plans.out" 2>&1 || { cat "$W/plans.out"; fail "plan"; }
lines=$(wc -l <"$W/plans.csv")
[ "$lines" = $((1 + 40 * 20)) ] && echo "ok: 40 plans x 20 steps + a header" || { echo "FAIL: $lines lines, expected 801"; fail=1; }
[ "$(head -n1 "$W/plans.csv")" = "demo,label,ratio,samples,seed,reward_weight,predict_status,plan_status,ess,step,q0,q1,q2,q3,q4,q5,q6" ] &&
  echo "ok: header" || { echo "FAIL: header $(head -n1 "$W/plans.csv")"; fail=1; }
grep -q "plans: kOk 40; mean ESS" "$W/plans.out" && echo "ok: summary: $(grep plans: "$W/plans.out")" ||
  { echo "FAIL: summary: $(cat "$W/plans.out")"; fail=1; }
# Float values at %.9g: no field of q has more than 9 significant digits.
long=$(awk -F, 'NR > 1 { for (i = 11; i <= NF; ++i) { s = $i; sub(/e.*/, "", s); gsub(/[-.]/, "", s); sub(/^0+/, "", s); if (length(s) > 9) n++ } } END { print n + 0 }' "$W/plans.csv")
[ "$long" = 0 ] && echo "ok: float values at %.9g" || { echo "FAIL: $long values longer than %.9g"; fail=1; }
"$MF" plan "$MCU" "$FX/test.csv" -q >"$W/stdout.csv" && cmp -s "$W/plans.csv" "$W/stdout.csv" &&
  echo "ok: standard output equals -o" || { echo "FAIL: plan to stdout differs from -o"; fail=1; }
# A double model prints %.17g; another ratio, seed and reward weight are carried into the rows
# (the model's weight is written as -1).
"$MF" plan "$MODELS/manipulator-x-sbc-double.mfm" "$FX/test.csv" --ratio 0.8 --seed 7 --reward-weight 0.5 -q >"$W/double.csv" || fail "plan double"
[ "$(wc -l <"$W/double.csv")" = $((1 + 40 * 50)) ] && awk -F, 'NR == 2 { exit !($3 == "0.8" && $5 == "7" && $6 == "0.5") }' "$W/double.csv" &&
  echo "ok: double model: 40 x 50 rows, ratio 0.8, seed 7, reward weight 0.5 in the rows" || { echo "FAIL: double model rows: $(sed -n 2p "$W/double.csv" | cut -c1-120)"; fail=1; }
awk -F, 'NR == 2 { exit !($6 == "-1") }' "$W/plans.csv" && echo "ok: the model's reward weight is written as -1" || { echo "FAIL: reward_weight $(sed -n 2p "$W/plans.csv" | cut -d, -f6)"; fail=1; }

# --- bad arguments: refused, the existing output untouched.
cp "$W/plans.csv" "$W/keep.csv"
expect_refused "--ratio 0" "--ratio: must be in (0, 1], got 0" "$MF" plan "$MCU" "$FX/test.csv" --ratio 0 -o "$W/plans.csv"
expect_refused "--ratio 1.5" "--ratio: must be in (0, 1], got 1.5" "$MF" plan "$MCU" "$FX/test.csv" --ratio 1.5 -o "$W/plans.csv"
expect_refused "--ratio nan" "--ratio: must be in (0, 1], got nan" "$MF" plan "$MCU" "$FX/test.csv" --ratio nan -o "$W/plans.csv"
expect_refused "--ratio abc" "--ratio" "$MF" plan "$MCU" "$FX/test.csv" --ratio abc -o "$W/plans.csv"
expect_refused "--seed -1" "--seed: must be an integer in 0 .. 18446744073709551615, got '-1'" \
  "$MF" plan "$MCU" "$FX/test.csv" --seed -1 -o "$W/plans.csv"
expect_refused "--seed 2^64" "got '18446744073709551616'" "$MF" plan "$MCU" "$FX/test.csv" --seed 18446744073709551616 -o "$W/plans.csv"
expect_refused "--reward-weight 2" "--reward-weight: must be in [0, 1] (negative: the model's weight), got 2" \
  "$MF" plan "$MCU" "$FX/test.csv" --reward-weight 2 -o "$W/plans.csv"
expect_refused "--reward-weight inf" "--reward-weight: must be in [0, 1]" "$MF" plan "$MCU" "$FX/test.csv" --reward-weight inf -o "$W/plans.csv"
expect_refused "a missing model" "$W/none.mfm: cannot open model file: No such file or directory" \
  "$MF" plan "$W/none.mfm" "$FX/test.csv" -o "$W/plans.csv"
awk -F, 'NR == 1 || $1 ~ /^(center_handover|left_swipe)_0[12]$/' "$FX/train.csv" >"$W/small.csv"
"$MF" train "$W/small.csv" -o "$W/norecog.mfm" --preset fuzz --clusters 2 --no-planning -q >/dev/null 2>&1 || fail "train --no-planning"
expect_refused "a model without planning" "norecog.mfm: the model has no planning sections" \
  "$MF" plan "$W/norecog.mfm" "$FX/test.csv" -o "$W/plans.csv"
cmp -s "$W/plans.csv" "$W/keep.csv" && echo "ok: the existing output is untouched" || { echo "FAIL: a refused run changed the output"; fail=1; }
exit $fail
