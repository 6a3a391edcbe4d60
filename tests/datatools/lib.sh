# Sourced by the data-tool scripts of this folder: their three arguments (MOTIONFLOW
# FIXTURE_DEMOS_DIR WORKDIR) as MF, FX, W; W made afresh; fail() ends the script with a message.
MF="$1"
FX="$2"
W="$3"
rm -rf "$W" && mkdir -p "$W" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
