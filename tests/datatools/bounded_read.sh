#!/usr/bin/env bash
# Inputs without a size are refused at once with the reason, never read without bound:
# /dev/zero and /dev/urandom as a model, demonstrations or URDF; a FIFO. Each command must fail (exit != 0) within the timeout and name the path.
# Usage: bounded_read.sh MOTIONFLOW DEMOS_DIR WORK_DIR
set -u
source "$(dirname "$0")/lib.sh" "$@"
expect_refused "inspect /dev/zero" "/dev/zero: is a character device, not a regular file" "$MF" inspect /dev/zero
expect_refused "train /dev/urandom" "/dev/urandom: is a character device, not a regular file" "$MF" train /dev/urandom -o "$W/m.mfm"
expect_refused "describe /dev/zero" "/dev/zero: is a character device, not a regular file" "$MF" describe /dev/zero
expect_refused "train --urdf /dev/zero" "/dev/zero: is a character device, not a regular file" "$MF" train "$FX/train.csv" -o "$W/u.mfm" --urdf /dev/zero
mkfifo "$W/fifo" || exit 1  # no writer: opening it must not wait for one either
expect_refused "train FIFO" "is a FIFO, not a regular file" "$MF" train "$W/fifo" -o "$W/f.mfm"
expect_refused "describe FIFO" "is a FIFO, not a regular file" "$MF" describe "$W/fifo"
expect_refused "recognize, model a FIFO" "not a regular file" "$MF" recognize "$W/fifo" "$FX/test.csv"
[ ! -e "$W/m.mfm" ] && [ ! -e "$W/u.mfm" ] && [ ! -e "$W/f.mfm" ] || { echo "FAIL: an output was written"; fail=1; }
exit $fail
