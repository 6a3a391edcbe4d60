#!/usr/bin/env bash
# motionflow-bench's figures beside their arithmetic work (apps/bench/bench_common.hpp): the GP
# sizes are the model's actual point counts (checked against `motionflow inspect` for the cluster
# GPs, and not the capacity where the demo GPs are smaller), the multiply-add count follows from
# those sizes, every ratio is the measured figure over its count, the replan at w_R = 1 is shown
# beside the exact reference (every inducing point) with a finite, small plan difference. A field
# missing or inconsistent fails.
# Usage: bench_output.sh MOTIONFLOW-BENCH MOTIONFLOW FIXTURES_DIR WORKDIR [bound]
#   bound: the --bound report (runs itself under callgrind; exit 77 = skipped without valgrind).
BENCH="$1"
MF="$2"
FX="$3"
W="$4"
MODE="${5:-timed}"
rm -rf "$W" && mkdir -p "$W" || exit 1
fail=0
ok() { echo "ok: $*"; }
bad() { echo "FAIL: $*"; fail=1; }

# field LINE_REGEX AWK_PROGRAM: the first line of $OUT matching the regex, through awk.
line() { grep -E -m1 -- "$1" "$OUT"; }
# num TEXT BEFORE: the number right after the fixed text BEFORE in TEXT.
num() { awk -v t="$2" '{ i = index($0, t); if (!i) exit 1; s = substr($0, i + length(t)); if (match(s, /^ *-?[0-9.e+-]+/)) { print substr(s, RSTART, RLENGTH) + 0; exit 0 } exit 1 }' <<<"$1"; }
# close A B REL [ABS]: |A - B| <= REL * max(|A|, |B|) + ABS (ABS: the printed rounding, default 0).
close() { awk -v a="$1" -v b="$2" -v r="$3" -v e="${4:-0}" 'BEGIN { d = a - b; if (d < 0) d = -d; m = (a < 0 ? -a : a); mb = (b < 0 ? -b : b); if (mb > m) m = mb; exit !(d <= r * m + e + 1e-300) }'; }

# check_sizes MODEL: the "GP sizes:" line of $OUT is sane and agrees with inspect; sets CL_* and DM_*.
check_sizes() {
  local model="$1" l
  l=$(line '^GP sizes: ') || { bad "$model: no 'GP sizes:' line"; return; }
  local form='^GP sizes: [0-9]+ cluster GPs of [0-9]+ / [0-9]+ / [0-9]+ points \(min / median / max; [0-9]+ in all, capacity [0-9]+ each\); [0-9]+ demo GPs of [0-9]+ / [0-9]+ / [0-9]+ points \(min / median / max; [0-9]+ in all, capacity [0-9]+ each\)$'
  DM_CAP=""
  grep -qE -- "$form" <<<"$l" &&
    read -r CL_N CL_MIN CL_MED CL_MAX CL_TOT CL_CAP DM_N DM_MIN DM_MED DM_MAX DM_TOT DM_CAP < <(grep -oE '[0-9]+' <<<"$l" | tr '\n' ' ')
  [ -n "$DM_CAP" ] || { bad "$model: 'GP sizes:' line not in the expected form: $l"; return; }
  local s
  for s in "$CL_N $CL_MIN $CL_MED $CL_MAX $CL_TOT $CL_CAP cluster" "$DM_N $DM_MIN $DM_MED $DM_MAX $DM_TOT $DM_CAP demo"; do
    set -- $s
    if [ "$1" -ge 1 ] && [ "$2" -ge 1 ] && [ "$2" -le "$3" ] && [ "$3" -le "$4" ] && [ "$4" -le "$6" ] &&
      [ "$5" -ge $(($1 * $2)) ] && [ "$5" -le $(($1 * $4)) ]; then
      ok "$model: $7 GPs: $1 of $2 / $3 / $4 points, $5 in all, capacity $6"
    else
      bad "$model: $7 GP sizes inconsistent: $s"
    fi
  done
  # The cluster GPs' sizes as inspect lists them, one line per cluster.
  local ins
  ins=$("$MF" inspect "$model" | sed -nE 's/^  cluster [0-9]+: +([0-9]+) GP points.*/\1/p' | sort -n |
    awk '{ v[NR] = $1; s += $1 } END { if (NR) print NR, v[1], v[int(NR / 2) + 1], v[NR], s }')
  [ "$ins" = "$CL_N $CL_MIN $CL_MED $CL_MAX $CL_TOT" ] && ok "$model: cluster GP sizes equal inspect's ($ins)" ||
    bad "$model: cluster GP sizes '$CL_N $CL_MIN $CL_MED $CL_MAX $CL_TOT' differ from inspect's '$ins'"
  # The demo GPs' sizes as inspect prints them.
  ins=$("$MF" inspect "$model" | sed -nE 's|^  demo GPs: ([0-9]+) of ([0-9]+) / ([0-9]+) / ([0-9]+) points \(min / median / max; ([0-9]+) in all, capacity ([0-9]+) each\)$|\1 \2 \3 \4 \5 \6|p')
  [ "$ins" = "$DM_N $DM_MIN $DM_MED $DM_MAX $DM_TOT $DM_CAP" ] && ok "$model: demo GP sizes equal inspect's ($ins)" ||
    bad "$model: demo GP sizes '$DM_N $DM_MIN $DM_MED $DM_MAX $DM_TOT $DM_CAP' differ from inspect's '$ins'"
}

# madds_range: the bounds on sum n (n + 1) / 2 + 7 n over the GPs from min / max (equal when every
# GP of a kind has one size).
madds_range() {
  awk -v cn="$CL_N" -v c0="$CL_MIN" -v c1="$CL_MAX" -v ct="$CL_TOT" -v dn="$DM_N" -v d0="$DM_MIN" -v d1="$DM_MAX" -v dt="$DM_TOT" \
    'BEGIN { lo = 0.5 * (c0 * (ct + cn) + d0 * (dt + dn)) + 7 * (ct + dt); hi = 0.5 * (c1 * (ct + cn) + d1 * (dt + dn)) + 7 * (ct + dt); print lo, hi }'
}
check_madds() {
  local model="$1" l m e lo hi
  l=$(line 'arithmetic work per grid sample: ') || { bad "$model: no update arithmetic line"; return; }
  m=$(num "$l" "per grid sample:") && e=$(num "$l" "(2 D + 1)) +") || { bad "$model: update arithmetic line unreadable: $l"; return; }
  read -r lo hi < <(madds_range)
  awk -v m="$m" -v lo="$lo" -v hi="$hi" 'BEGIN { exit !(m >= lo - 0.5 && m <= hi + 0.5) }' &&
    ok "$model: $m multiply-adds per grid sample, within [$lo, $hi] from the GP sizes" ||
    bad "$model: $m multiply-adds per grid sample outside [$lo, $hi] from the GP sizes"
  [ "$e" = $((CL_TOT + DM_TOT)) ] && ok "$model: $e exponentials = every GP point" || bad "$model: $e exponentials, expected $((CL_TOT + DM_TOT))"
  MADDS="$m"
}

if [ "$MODE" = timed ]; then
  for model in "$FX/models/manipulator-x-mcu-float.mfm" "$FX/models/baxter-sbc-double.mfm"; do
    flag=""
    case "$model" in *mcu*) flag=--mcu ;; esac
    OUT="$W/$(basename "$model").txt"
    "$BENCH" $flag --model "$model" --pushes 300 --plans 3 >"$OUT" 2>&1 || { cat "$OUT"; bad "$model: bench exit $?"; continue; }
    check_sizes "$model"
    case "$model" in
      *sbc*) [ "$DM_MAX" -lt "$DM_CAP" ] && [ "$DM_MIN" -lt "$DM_MAX" ] && ok "$model: demo GP sizes $DM_MIN to $DM_MAX, not the capacity $DM_CAP" ||
        bad "$model: demo GP sizes $DM_MIN to $DM_MAX: the capacity ($DM_CAP) printed as the size?" ;;
    esac
    check_madds "$model"
    # ns per multiply-add = the update's median ns / multiply-adds.
    u=$(line '^recognizer update, every sample computed') && med=$(num "$u" "median") &&
      r=$(num "$(line 'arithmetic work per grid sample: ')" "exponentials: median") &&
      close "$r" "$(awk -v a="$med" -v b="$MADDS" 'BEGIN { print a / b }')" 0.01 0.0006 &&
      ok "$model: $r ns per multiply-add = $med ns / $MADDS" || bad "$model: ns per multiply-add inconsistent ($r, $med ns, $MADDS)"
    # The replan at w_R = 1 beside the exact reference.
    p=$(line '^replan at w_R = 1 ') || { bad "$model: no 'replan at w_R = 1' line"; continue; }
    read -r na0 na1 na2 nu < <(sed -nE 's/.*N_A ([0-9]+) \/ ([0-9]+) \/ ([0-9]+) of ([0-9]+),.*/\1 \2 \3 \4/p' <<<"$p")
    q=$(num "$p" "max |q_default - q_exact| =")
    dm=$(num "$p" "max) median") && xm=$(num "$p" "exact (every inducing point) median")
    if [ -n "$nu" ] && [ "$na0" -ge 1 ] && [ "$na0" -le "$na1" ] && [ "$na1" -le "$na2" ] && [ "$na2" -le "$nu" ] && [ -n "$q" ] &&
      awk -v q="$q" 'BEGIN { exit !(q >= 0 && q < 1e-6) }' && [ -n "$dm" ] && [ -n "$xm" ]; then
      ok "$model: w_R = 1: N_A $na0 / $na1 / $na2 of $nu, default median $dm ms, exact median $xm ms, max |q difference| $q"
    else
      bad "$model: 'replan at w_R = 1' line inconsistent: $p"
    fi
    a=$(line '^  arithmetic work per round: ') && ex=$(num "$a" "S T N_A =") && exx=$(num "$a" "(exact:") &&
      [ "$(awk -v e="$ex" -v n="$na1" -v x="$exx" -v nu="$nu" 'BEGIN { print (e * nu == x * n) }')" = 1 ] &&
      ok "$model: reward exponentials $ex at N_A $na1, $exx at N_U $nu" || bad "$model: replan arithmetic line inconsistent: $a"
    # Joints: the arm's (7), not printed as a capacity alone.
    grep -qE '^model .* J = 7 joints \(capacity 7\)$' "$OUT" && ok "$model: J = 7 joints" || bad "$model: model line: $(head -n1 "$OUT")"
  done
else
  model="$FX/models/manipulator-x-mcu-float.mfm"
  OUT="$W/bound.txt"
  "$BENCH" --mcu --model "$model" --bound --plans 3 --pushes 20 >"$OUT" 2>&1
  rc=$?
  [ $rc = 77 ] && { cat "$OUT"; exit 77; }
  [ $rc = 0 ] || { cat "$OUT"; bad "--bound exit $rc"; exit 1; }
  check_sizes "$model"
  check_madds "$model"
  lanes=$(num "$(line 'arithmetic work per grid sample: ')" "exponentials; at")
  [ "$lanes" = 4 ] && ok "float: $lanes lanes of 128 bits" || bad "float: $lanes lanes"
  # Each update row: instructions / multiply-adds and x the lane bound agree with its count.
  for what in "typical, median (1 grid sample):" "typical, worst (1 grid sample):" "worst case (64 grid samples):"; do
    l=$(grep -F -m1 -- "  $what" "$OUT") || { bad "no update row '$what'"; continue; }
    n=1
    case "$what" in worst\ case*) n=64 ;; esac
    i=$(num "$l" "$what") && per=$(num "$l" "instructions =") && xb=$(num "$l" "per multiply-add,") &&
      close "$per" "$(awk -v i="$i" -v m="$MADDS" -v n="$n" 'BEGIN { print i / (m * n) }')" 0.01 0.006 &&
      close "$xb" "$(awk -v i="$i" -v m="$MADDS" -v n="$n" -v l="$lanes" 'BEGIN { print i * l / (m * n) }')" 0.01 0.06 &&
      awk -v p="$per" 'BEGIN { exit !(p > 1) }' &&
      ok "update $what $i instructions = $per per multiply-add, $xb x the bound" || bad "update row inconsistent: $l"
  done
  # The replan rows: default and exact, instructions and their ratios to the counts.
  a=$(line '^  arithmetic work per round: S T N_A = ') || bad "no replan arithmetic line"
  per_exp=$(num "$a" "S T N_A =")
  read -r nu < <(sed -nE 's/.*every_inducing, N_A = N_U = ([0-9]+)\).*/\1/p' "$OUT")
  ins=$(line '^  instructions +default: ')
  fk=$(line '^  per forward kinematics +default: ')
  ex=$(line '^  per reward exponential +default: ')
  xm=$(num "$ins" "exact: median") && xe=$(num "$ex" "exact: median") && dmed=$(num "$ins" "default: median") &&
    dw=$(num "$ins" "worst") && [ -n "$nu" ] && close "$xe" "$(awk -v i="$xm" -v e="$per_exp" -v n="$nu" 'BEGIN { print i / (e * n) }')" 0.01 0.06 &&
    awk -v m="$dmed" -v w="$dw" 'BEGIN { exit !(m > 0 && m <= w) }' && [ -n "$fk" ] &&
    ok "replan: default median $dmed, worst $dw; exact median $xm = $xe per reward exponential at N_U = $nu" ||
    bad "replan rows inconsistent: $ins / $ex / $fk"
  q=$(num "$(line '^  plans: max \|q_default - q_exact\| = ')" "q_exact| =")
  [ -n "$q" ] && awk -v q="$q" 'BEGIN { exit !(q >= 0 && q < 1e-6) }' && ok "plans: max |q difference| $q" || bad "no or too large plan difference: '$q'"
fi
exit $fail
