#!/usr/bin/env bash
# The CSV rules of docs/data-format.md: labels with a comma or a quote are written quoted
# (RFC 4180) by recognize and read back; a data row with more fields than the header is an error
# naming the file, line and both counts; a label longer than a model stores (31 bytes,
# format::kLabelBytes - 1) is refused at training with the label, its length and the limit; a
# directory is reported as one; a file that cannot be opened is reported with the errno text; a
# URDF joint name longer than a model stores is refused too (the plans name their joints).
# Usage: csv_rules.sh MOTIONFLOW DEMOS_DIR WORK_DIR
set -u
source "$(dirname "$0")/lib.sh" "$@"
# Fields of each line of a CSV file, quotes respected (RFC 4180; no line breaks inside fields).
field_counts() {
  awk '{ n = 1; q = 0; for (i = 1; i <= length($0); i++) { c = substr($0, i, 1);
         if (c == "\"") q = !q; else if (c == "," && !q) n++ } print n }' "$1" | sort -u
}

# --- labels with a comma and a quote: the model keeps them, recognize quotes them.
odd='"center,handover ""x"""'  # as a CSV field; the label is: center,handover "x"
sed "s/,center_handover,/,$odd,/" "$FX/train.csv" >"$W/train.csv"
sed "s/,center_handover,/,$odd,/" "$FX/test.csv" >"$W/test.csv"
"$MF" train "$W/train.csv" -o "$W/m.mfm" -q >/dev/null || fail "train on labels with a comma"
"$MF" recognize "$W/m.mfm" "$W/test.csv" -o "$W/rec.csv" >"$W/rec.out" 2>&1 || fail "recognize"
counts=$(field_counts "$W/rec.csv")
if [ "$(wc -l <<<"$counts")" != 1 ]; then echo "FAIL: recognize rows have different field counts: $counts"; fail=1
else echo "ok: recognize: every row has $counts fields"; fi
if grep -qF "center_handover_11,$odd,0.2," "$W/rec.csv" && grep -qF ",$odd,0." "$W/rec.csv" &&
   [ "$(grep -cF "$odd" "$W/rec.csv")" -ge 5 ]; then echo "ok: recognize quotes the label and the cluster label"
else echo "FAIL: recognize did not quote the label: $(grep -m1 center_handover_11 "$W/rec.csv")"; fail=1; fi
grep -q "ratio 1.00: accuracy" "$W/rec.out" || { echo "FAIL: no accuracy: $(cat "$W/rec.out")"; fail=1; }
# The same through standard output.
"$MF" recognize "$W/m.mfm" "$W/test.csv" -q >"$W/rec2.csv" && cmp -s "$W/rec.csv" "$W/rec2.csv" ||
  { echo "FAIL: recognize to stdout differs from -o"; fail=1; }

# --- a data row with more fields than the header.
awk 'NR == 5 { print $0 ",0.5"; next } { print }' "$FX/test.csv" >"$W/extra.csv"
msg="$W/extra.csv:5: row has 10 fields, expected 9"
expect_refused "describe, a row with an extra field" "$msg" "$MF" describe "$W/extra.csv"
expect_refused "train, a row with an extra field" "$msg" "$MF" train "$W/extra.csv" -o "$W/x.mfm" -q
expect_refused "recognize, a row with an extra field" "$msg" "$MF" recognize "$W/m.mfm" "$W/extra.csv" -q
awk 'NR == 7 { sub(/,[^,]*$/, ""); } { print }' "$FX/test.csv" >"$W/short.csv"
expect_refused "describe, a row with a missing field" "$W/short.csv:7: row has 8 fields, expected 9" "$MF" describe "$W/short.csv"

# --- a label longer than a model stores (31 bytes): refused at training, named, with the limit.
long=center_handover_with_a_much_longer_name_40  # 42 bytes
sed "s/,center_handover,/,$long,/" "$FX/train.csv" >"$W/long.csv"
expect_refused "train, a 42-byte label" "has label '$long' of 42 bytes; a model stores labels of at most 31 bytes" \
  "$MF" train "$W/long.csv" -o "$W/long.mfm" -q
[ ! -e "$W/long.mfm" ] || { echo "FAIL: a model with a cut label was written"; fail=1; }
expect_refused "eval, a 42-byte label" "of 42 bytes; a model stores labels of at most 31 bytes" \
  "$MF" eval --train "$W/long.csv" --test "$FX/test.csv" --out "$W/ev" --no-plots -q
ok31=center_handover_with_31_bytes_x  # exactly the limit: accepted
sed "s/,center_handover,/,$ok31,/" "$FX/train.csv" >"$W/ok31.csv"
if "$MF" train "$W/ok31.csv" -o "$W/ok31.mfm" -q >/dev/null 2>&1 && "$MF" inspect "$W/ok31.mfm" | grep -qF "$ok31"; then
  echo "ok: a 31-byte label is stored whole"
else echo "FAIL: a 31-byte label was not stored whole"; fail=1; fi

# --- a directory, and files that cannot be opened (with the errno text).
mkdir "$W/dir.csv"
expect_refused "describe a directory" "$W/dir.csv: is a directory, not a regular file" "$MF" describe "$W/dir.csv"
expect_refused "train a directory" "$W/dir.csv: is a directory, not a regular file" "$MF" train "$W/dir.csv" -o "$W/d.mfm"
expect_refused "recognize, demos a directory" "$W/dir.csv: is a directory, not a regular file" \
  "$MF" recognize "$W/m.mfm" "$W/dir.csv"
expect_refused "recognize, model a directory" "$W/dir.csv: is a directory, not a regular file" \
  "$MF" recognize "$W/dir.csv" "$FX/test.csv"
expect_refused "inspect a directory" "$W/dir.csv: is a directory, not a regular file" "$MF" inspect "$W/dir.csv"
expect_refused "describe a path below a file" "$FX/test.csv/x: cannot open: Not a directory" "$MF" describe "$FX/test.csv/x"
ln -s "$W/nowhere.csv" "$W/dangling.csv"
expect_refused "describe a dangling symlink" "$W/dangling.csv: cannot open: No such file or directory" \
  "$MF" describe "$W/dangling.csv"
expect_refused "recognize, model a dangling symlink" "$W/dangling.csv: cannot open model file: No such file or directory" \
  "$MF" recognize "$W/dangling.csv" "$FX/test.csv"
if [ "$(id -u)" = 0 ]; then
  echo "note: root: a chmod 000 file is readable for root, the Permission denied case is skipped"
else
  cp "$FX/test.csv" "$W/noread.csv" && chmod 000 "$W/noread.csv"
  expect_refused "describe an unreadable file" "$W/noread.csv: cannot open: Permission denied" "$MF" describe "$W/noread.csv"
fi
# --- a joint name longer than a model stores (the plans name their joints): refused, not cut.
longj=joint_of_a_manipulator_with_a_long_name_44  # 42 bytes
sed "s/<joint name=\"joint4\"/<joint name=\"$longj\"/; s/joint=\"joint4\"/joint=\"$longj\"/g" \
  "$(dirname "$FX")/robots/manipulator_x_7dof.urdf" >"$W/long_joint.urdf"
grep -q "$longj" "$W/long_joint.urdf" || { echo "FAIL: could not plant the long joint name"; fail=1; }
expect_refused "train --urdf, a 42-byte joint name" "joint '$longj' has a name of 42 bytes; a model stores joint names of at most 31 bytes" \
  "$MF" train "$FX/train.csv" -o "$W/long_joint.mfm" --urdf "$W/long_joint.urdf" -q
[ ! -e "$W/long_joint.mfm" ] || { echo "FAIL: a model with a cut joint name was written"; fail=1; }

exit $fail
