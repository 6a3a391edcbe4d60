# Sourced by the data-tool scripts of this folder: their three arguments (MOTIONFLOW
# FIXTURE_DEMOS_DIR WORKDIR) as MF, FX, W; W made afresh; fail() ends the script with a message;
# expect_refused checks a command fails in time with a message, and sets fail=1 (the exit code)
# if not.
MF="$1"
FX="$2"
W="$3"
rm -rf "$W" && mkdir -p "$W" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
fail=0
# expect_refused WHAT TEXT COMMAND...: COMMAND (stdin /dev/null) must exit non-zero within
# ${MF_REFUSE_TIMEOUT:-30} s, its output containing TEXT (a fixed string).
expect_refused() {
  local what="$1" text="$2"; shift 2
  local out rc t=${MF_REFUSE_TIMEOUT:-30}
  out=$(timeout "$t" "$@" 2>&1 </dev/null); rc=$?
  if [ $rc -eq 124 ]; then echo "FAIL: $what: still running after $t s"; fail=1; return; fi
  if [ $rc -eq 0 ]; then echo "FAIL: $what: accepted (exit 0)"; fail=1; return; fi
  if ! grep -qF -- "$text" <<<"$out"; then echo "FAIL: $what: message lacks '$text': $out"; fail=1; return; fi
  echo "ok: $what: $(grep -F -- "$text" <<<"$out" | head -n1)"
}
