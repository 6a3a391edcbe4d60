#!/usr/bin/env bash
# Every tool on data unlike ours: 30 Hz, another coordinate frame (y up, offset), durations from
# 0.8x to 3x, a second of rest added at both ends (hundreds of samples per demo). Checks that
# train, inspect, recognize and eval run, that every RMS is finite and that recognition at full
# observation is far above chance; then the same without the label column (evaluation, intention
# switch by recognised cluster). Usage: foreign_data.sh MOTIONFLOW WORKDIR
set -euo pipefail
MF="$1"
W="$2"
rm -rf "$W" && mkdir -p "$W"
"$MF" synth -o "$W/src" --per-mode 8 --seed 7 >/dev/null
for f in train test; do
  "$MF" transform "$W/src/$f.csv" -o "$W/$f.csv" --rate 30 --frame y,z,x --translate 2.0,0.9,-1.5 \
    --time-scale 1,2.5,1.6,0.8,3 --rest 1.0 >/dev/null
done
"$MF" train "$W/train.csv" -o "$W/model.mfm" --arm baxter -q
"$MF" inspect "$W/model.mfm" >/dev/null
"$MF" train "$W/train.csv" -o "$W/model-cart.mfm" --arm cartesian -q
"$MF" eval --train "$W/train.csv" --test "$W/test.csv" --out "$W/eval" --no-plots --no-mip-tuning \
  --no-ablation --obstacle-runs 4 -q >"$W/eval.txt"
rows=$(($(wc -l <"$W/eval/rms.csv") - 1))
expected=$((2 * 4 * 5 * 16))  # protocols x methods x ratios x test demos
[ "$rows" -eq "$expected" ] || { echo "rms.csv has $rows rows, expected $expected"; exit 1; }
# Every RMS a plain finite number in [0, 10) (a NaN or inf fails the pattern, not only the range).
awk -F, 'NR > 1 && !($6 ~ /^[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?$/ && $6 + 0 < 10) { bad = 1; print "bad RMS: " $0 }
         END { exit bad }' "$W/eval/rms.csv"
# Recognition at full observation: the cluster's majority label equals the demo's label for at
# least half of the test demos (chance: a quarter).
awk -F, 'NR > 1 && $1 == "1.00" { n++; if ($3 == $5) ok++ } END { printf "full-observation accuracy %d/%d\n", ok, n; exit !(ok * 2 >= n) }' \
  "$W/eval/recognition.csv"
grep -E "^(iaal|mip) " "$W/eval.txt"
# Without labels: eval still runs every experiment; the intention switch uses the clusters the
# recogniser gives the whole demos.
for f in train test; do
  awk -F, 'BEGIN { OFS = "," } { for (i = 1; i <= NF; ++i) if (NR == 1 && $i == "label") drop = i;
           out = ""; for (i = 1; i <= NF; ++i) if (i != drop) out = out (out == "" ? "" : ",") $i; print out }' \
    "$W/$f.csv" >"$W/$f-nolabel.csv"
done
head -1 "$W/train-nolabel.csv" | grep -q label && { echo "label column not removed"; exit 1; }
"$MF" eval --train "$W/train-nolabel.csv" --test "$W/test-nolabel.csv" --out "$W/eval-nolabel" --no-plots \
  --no-mip-tuning --no-ablation --obstacle-runs 2 -q >"$W/eval-nolabel.txt"
rows=$(($(wc -l <"$W/eval-nolabel/rms.csv") - 1))
[ "$rows" -eq "$expected" ] || { echo "unlabelled: rms.csv has $rows rows, expected $expected"; exit 1; }
grep -E "case 0 \(cluster [0-9]+ -> cluster [0-9]+\)" "$W/eval-nolabel.txt" ||
  { echo "unlabelled: no intention-switch case between two clusters"; cat "$W/eval-nolabel.txt"; exit 1; }
