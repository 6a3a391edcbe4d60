#!/usr/bin/env bash
# `motionflow split` on the bundled demos (train + test = 80 demos, 20 per label): every demo in
# exactly one file, the test fraction per label, the same seed the same files, --max-train caps
# with the labels' proportions, and bad arguments or input fail with a message naming them.
# Usage: split.sh MOTIONFLOW FIXTURE_DEMOS_DIR WORKDIR
set -euo pipefail
source "$(dirname "$0")/lib.sh" "$@"
{ cat "$FX/train.csv"; tail -n +2 "$FX/test.csv"; } >"$W/all.csv"
ids() { tail -n +2 "$1" | cut -d, -f1 | uniq; }
ids "$W/all.csv" | sort >"$W/all.ids"
[ "$(wc -l <"$W/all.ids")" -eq 80 ] || fail "expected 80 demos in the input"

"$MF" split "$W/all.csv" -o "$W/a" --test-fraction 0.25 --seed 3 >"$W/a.txt"
cat "$W/a.txt"
{ ids "$W/a/train.csv"; ids "$W/a/test.csv"; } | sort >"$W/a.ids"
cmp -s "$W/all.ids" "$W/a.ids" || fail "train + test is not the input's demos, each once"
[ "$(ids "$W/a/test.csv" | wc -l)" -eq 20 ] || fail "test file should hold 20 demos"
for l in center_handover right_handover right_swipe left_swipe; do
  n=$(tail -n +2 "$W/a/test.csv" | cut -d, -f1,2 | uniq | grep -c ",$l\$" || true)
  [ "$n" -eq 5 ] || fail "label $l has $n test demos, expected 5"
done
# Rows are copied whole: the train file's rows are rows of the input.
tail -n +2 "$W/a/train.csv" | sort >"$W/a.rows"
tail -n +2 "$W/all.csv" | sort >"$W/all.rows"
[ -z "$(comm -23 "$W/a.rows" "$W/all.rows")" ] || fail "train.csv has rows that are not in the input"

"$MF" split "$W/all.csv" -o "$W/b" --test-fraction 0.25 --seed 3 >/dev/null
cmp -s "$W/a/train.csv" "$W/b/train.csv" && cmp -s "$W/a/test.csv" "$W/b/test.csv" || fail "same seed, other files"
"$MF" split "$W/all.csv" -o "$W/c" --test-fraction 0.25 --seed 4 >/dev/null
cmp -s "$W/a/test.csv" "$W/c/test.csv" && fail "another seed gave the same test file"

"$MF" split "$W/all.csv" -o "$W/d" --test-fraction 0.5 --max-train 22 >"$W/d.txt"
[ "$(ids "$W/d/train.csv" | wc -l)" -eq 22 ] || fail "--max-train 22 did not cap the train file at 22"
grep -q "18 left out" "$W/d.txt" || fail "the demos left out are not reported"

# A label with a single demo goes to train; the others still split.
awk -F, 'NR == 1 || $1 !~ /^left_swipe_/ || $1 == "left_swipe_01"' "$W/all.csv" >"$W/one.csv"
[ "$(ids "$W/one.csv" | grep -c '^left_swipe')" -eq 1 ] || fail "expected one left swipe in one.csv"
"$MF" split "$W/one.csv" -o "$W/f" --test-fraction 0.5 >/dev/null
[ "$(ids "$W/f/train.csv" | grep -c '^left_swipe')" -eq 1 ] || fail "the single left swipe is not in train.csv"
[ "$(ids "$W/f/test.csv" | grep -c '^left_swipe' || true)" -eq 0 ] || fail "the single left swipe is in test.csv"

# --max-train as small as the number of labels: one train demo each, however unequal the labels.
awk -F, 'NR == 1 || $1 ~ /^center_handover_/ || $1 ~ /_01$/' "$W/all.csv" >"$W/uneven.csv"
"$MF" split "$W/uneven.csv" -o "$W/g" --max-train 4 >/dev/null
[ "$(ids "$W/g/train.csv" | wc -l)" -eq 4 ] || fail "--max-train 4 over 4 unequal labels did not give 4 train demos"
for l in center_handover right_handover right_swipe left_swipe; do
  [ "$(ids "$W/g/train.csv" | grep -c "^$l")" -eq 1 ] || fail "label $l has not exactly one train demo"
done

expect_error() {  # expect_error TEXT ARGS...: non-zero exit, TEXT in stderr
  local text="$1"; shift
  if "$MF" "$@" >"$W/out.txt" 2>"$W/err.txt"; then fail "'$*' succeeded"; fi
  grep -q -- "$text" "$W/err.txt" || { cat "$W/err.txt"; fail "'$*': stderr does not mention '$text'"; }
}
expect_error "--test-fraction" split "$W/all.csv" -o "$W/e" --test-fraction 1
expect_error "--test-fraction" split "$W/all.csv" -o "$W/e" --test-fraction 0
expect_error "--max-train" split "$W/all.csv" -o "$W/e" --max-train 3
expect_error "no_such.csv" split "$W/no_such.csv" -o "$W/e"
printf 'demo,label,t,hx,hy,hz\nd1,a,0,0,0,0\nd1,a,0.1,0,0,x\n' >"$W/bad.csv"
expect_error "bad.csv:3" split "$W/bad.csv" -o "$W/e"
awk -F, 'NR == 1 || $1 ~ /_01$/' "$W/all.csv" >"$W/singles.csv"
expect_error "nothing is left for the test file" split "$W/singles.csv" -o "$W/e"
# Without labels or robot columns the files keep the input's columns.
cut -d, -f1,3-6 "$W/all.csv" >"$W/hand.csv"
"$MF" split "$W/hand.csv" -o "$W/h" >/dev/null
[ "$(head -1 "$W/h/train.csv")" = "demo,t,hx,hy,hz" ] || fail "split added columns: $(head -1 "$W/h/train.csv")"
echo "split: all checks passed"
