# The fragile mark's tolerance through the command line and --batch (sourced by run_cli_tests.sh): issue 25.
D="$M/semiregular/wtt_dragon_500_2000_8000_32000.off"
"$HWM" normalize "$D" "$T/fd.off" > /dev/null
DIAG=$("$HWM" info "$T/fd.off" --json | python3 -c "import json,sys; print(json.load(sys.stdin)['bbox']['diagonal'])")
for rel in 1e-6 1e-5 1e-4; do
  TOL=$(python3 -c "print($rel * $DIAG)")
  "$HWM" embed "$T/fd.off" "$T/fd_$rel.off" --key ft --robust 0123456789abcdef --hc-text tol --fragile \
    --fragile-tolerance "$TOL" --save-params "$T/fp_$rel.json" > /dev/null
  check "embed with --fragile-tolerance $rel of the diagonal" test $? -eq 0
  check "saved parameters carry the fragile steps ($rel)" python3 -c "import json; s=json.load(open('$T/fp_$rel.json'))['fragile_steps']; assert s['rho'] > 0 and s['lattice_step'] > 0, s"
  "$HWM" verify "$T/fd_$rel.off" --key ft --params "$T/fp_$rel.json" --json > "$T/fv1.json"
  check "verify --params: 0 invalid vertices ($rel)" test "$(json "$T/fv1.json" "['fragile']['invalid_vertices']")" = 0
  check "verify --params: steps from the parameters ($rel)" test "$(json "$T/fv1.json" "['fragile']['steps_source']")" = parameters
  "$HWM" verify "$T/fd_$rel.off" --key ft --fragile-tolerance "$TOL" --json > "$T/fv2.json"
  check "verify --fragile-tolerance: 0 invalid vertices ($rel)" test "$(json "$T/fv2.json" "['fragile']['invalid_vertices']")" = 0
  "$HWM" extract "$T/fd_$rel.off" --key ft --params "$T/fp_$rel.json" --json > "$T/fx.json"
  check "extract --params: fragile 0 invalid, text intact ($rel)" python3 -c "import json; d=json.load(open('$T/fx.json')); assert d['fragile']['invalid_vertices'] == 0 and d['high_capacity']['intact'], d['fragile']"
done
# Default storage: a file re-saved by another tool at 7 significant digits (with reordering) verifies.
"$HWM" embed "$T/fd.off" "$T/fdd.off" --key ft --fragile --hc-text tol --save-params "$T/fpd.json" > "$T/fe.txt"
check "embed reports the fragile tolerance" grep -q "fragile tolerance: vertex moves up to" "$T/fe.txt"
"$HWM" attack "$T/fdd.off" "$T/fdd7.off" --reorder --precision 7 > /dev/null
"$HWM" verify "$T/fdd7.off" --key ft --params "$T/fpd.json" --json > "$T/fv3.json"
check "7 digits + reordering: 0 invalid vertices" test "$(json "$T/fv3.json" "['fragile']['invalid_vertices']")" = 0
"$HWM" verify "$T/fdd7.off" --key ft > "$T/fv3.txt"
check "verify says what the mark was made for" grep -q "made for: vertex moves up to" "$T/fv3.txt"
"$HWM" verify "$T/fdd7.off" --key wrong --json > "$T/fv4.json"
check "a wrong key flags nearly everything" python3 -c "import json; f=json.load(open('$T/fv4.json'))['fragile']; assert f['invalid_vertices'] > 0.99 * (f['valid_vertices'] + f['invalid_vertices']), f"
# The paper's scheme: --paper keeps Delta_theta 60 and Delta_r 0.004, and it verifies without flags.
"$HWM" embed "$T/fd.off" "$T/fdp.off" --key ft --fragile --paper --json > "$T/fep.json"
check "--paper: the paper's fragile steps" python3 -c "import json; f=json.load(open('$T/fep.json'))['fragile']; assert f['delta_theta'] == 60 and f['delta_r'] == 0.004 and f['steps']['rho'] == 0, f"
"$HWM" verify "$T/fdp.off" --key ft --json > "$T/fvp.json"
check "--paper output verifies with the defaults" test "$(json "$T/fvp.json" "['fragile']['invalid_vertices']")" = 0
# Bad values are refused with a named error.
"$HWM" embed "$T/fd.off" "$T/bad.off" --key ft --fragile --fragile-tolerance -1 > /dev/null 2> "$T/err.txt"
check "negative --fragile-tolerance is refused" grep -q -- "--fragile-tolerance" "$T/err.txt"
check "nothing written for a refused tolerance" test ! -e "$T/bad.off"
"$HWM" embed "$T/fd.off" "$T/bad.off" --key ft --fragile --storage digits:0 > /dev/null 2> "$T/err.txt"
check "a bad --storage is refused" grep -q -- "--storage" "$T/err.txt"
# A batch job with the tolerance in its parameters.
TOL=$(python3 -c "print(1e-5 * $DIAG)")
cat > "$T/fjob.json" <<JOB
{"input": "$(realpath "$T/fd.off")", "key": "ft", "params": {"fragile_tolerance": $TOL},
 "embed": {"robust": "c0ffee0123456789", "fragile": true}}
JOB
env -u DISPLAY "$HWM" --batch "$T/fjob.json" --out "$T/fbatch" --quiet
check "batch with fragile_tolerance exits 0" test $? -eq 0
check "batch: the watermarked mesh verifies (0 invalid)" python3 -c "import json; d=json.load(open('$T/fbatch/summary.json')); assert d['watermarked']['fragile']['invalid_vertices'] == 0, d['watermarked']['fragile']; assert d['embed']['fragile']['steps']['rho'] > 0"
