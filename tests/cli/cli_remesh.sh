# The remesher's command line (sourced by run_cli_tests.sh). The stress catalogue is written by hwm
# stress-shapes; a missed target writes the best state reached after a warning and proposes a size (--strict:
# nothing written, exit 3); auto finds one; --batch too.
"$HWM" stress-shapes --list --json > "$T/ss_list.json"
check "stress-shapes --list names the catalogue" python3 -c "import json; n=[s['name'] for s in json.load(open('$T/ss_list.json'))]; assert n[:3] == ['quadruped', 'hand', 'figure'] and len(n) == 9, n"
"$HWM" stress-shapes "$T/ss" --only creases,open_tube --json > "$T/ss.json"
check "stress-shapes writes the chosen shapes" test -s "$T/ss/creases.off" -a -s "$T/ss/open_tube.off" -a ! -e "$T/ss/hand.off"
"$HWM" info "$T/ss/open_tube.off" --json > "$T/tube_info.json"
check "the open tube has four boundary loops" test "$(json "$T/tube_info.json" "['boundary_loops']")" = 4
"$HWM" stress-shapes "$T/ss" --only camel 2> "$T/ss_bad.err"
check "an unknown shape is refused (exit 2)" test $? -eq 2
check "the refusal names the known shapes" grep -q "unknown stress shape 'camel' (known: quadruped, hand" "$T/ss_bad.err"
"$HWM" stress-shapes "$T/ss2" --only creases > /dev/null
check "the catalogue is the same file on every run" cmp -s "$T/ss/creases.off" "$T/ss2/creases.off"

# A target no base size can meet (HD 1e-7 on a curved tube; the prism's map alone is exact, so not on it).
# By default the best state is written after a warning (exit 0); --strict writes nothing and exits 3.
"$HWM" remesh "$T/ss/open_tube.off" "$T/c_best.off" --base-vertices 60 --levels 2 --max-hd 0.00001 --budget 20 --json \
  > "$T/c_best.json" 2> "$T/c_best.err"
check "a missed target still writes the best state (exit 0)" test $? -eq 0 -a -s "$T/c_best.off"
check "the warning names the miss, the file and --strict" grep -q "warning: .*open_tube.off: at 60 base vertices the remesh misses HD.*written to .*c_best.off anyway, the best state reached (--strict" "$T/c_best.err"
check "the JSON says the targets missed and the mesh written" python3 -c "
import json; d=json.load(open('$T/c_best.json'))
assert not d['targets_met'] and d['written'] and d['missed'][0].startswith('HD'), d"
"$HWM" info "$T/c_best.off" --json > "$T/c_best_info.json"
check "the best state written is semiregular with J = 2" test "$(json "$T/c_best_info.json" "['levels']")" = 2
"$HWM" remesh "$T/ss/open_tube.off" "$T/c_out.off" --base-vertices 60 --levels 2 --max-hd 0.00001 --budget 20 --json --strict \
  > "$T/c_miss.json" 2> "$T/c_miss.err"
check "--strict: a missed target exits 3" test $? -eq 3
check "--strict: a missed target writes nothing" test ! -e "$T/c_out.off"
check "the miss is said, with the file" grep -q "open_tube.off: at 60 base vertices the remesh misses HD" "$T/c_miss.err"
check "the JSON says what missed and that nothing was written" python3 -c "
import json; d=json.load(open('$T/c_miss.json'))
assert not d['targets_met'] and not d['written'] and d['missed'][0].startswith('HD'), d['missed']
assert d['proposed_base_vertices'] is None and len(d['proposal_tried']) >= 1 and d['proposal_tried'][0]['base_vertices'] == 90, d['proposal_tried']
assert len(d['level_quality']) == 3 and abs(d['targets']['max_hd_relative'] - 1e-7) < 1e-20"
check "no size met it within the budget, said so" grep -q "no base size up to .* met them within the budget" "$T/c_miss.err"
# A budget shorter than one try: no search is started, and the warning and the JSON say why.
"$HWM" remesh "$T/ss/open_tube.off" "$T/c_fast.off" --base-vertices 60 --levels 2 --max-hd 0.00001 --budget 0.01 --json \
  > "$T/c_fast.json" 2> "$T/c_fast.err"
check "a budget shorter than one try still writes the best state (exit 0)" test $? -eq 0 -a -s "$T/c_fast.off"
check "the JSON says the search was skipped and why" python3 -c "
import json; d = json.load(open('$T/c_fast.json'))
assert d['proposed_base_vertices'] is None and 'over the --budget of 0.01 s' in d['proposal_skipped'], d.get('proposal_skipped')
assert 'proposal_tried' not in d"
check "the warning says no larger size was searched" grep -q "so no larger size was searched (--budget S searches)" "$T/c_fast.err"
"$HWM" remesh "$T/ss/open_tube.off" "$T/c_out.off" --base-vertices 60 --levels 2 --max-hd 0.00001 --allow-missed --no-propose \
  > /dev/null 2> "$T/c_allow.err"
check "--allow-missed writes the mesh and warns" test $? -eq 0 -a -s "$T/c_out.off"
check "--allow-missed says so" grep -q "warning: .*written to .* as asked (--allow-missed)" "$T/c_allow.err"
"$HWM" remesh "$T/ss/creases.off" "$T/c_out2.off" --base-vertices 60 --levels 2 --min-angle 25 2> "$T/bad_angle.err"
check "a floor out of range is refused (exit 2)" test $? -eq 2
check "the refusal names --min-angle" grep -q -- "--min-angle must be in \[0, 20\]" "$T/bad_angle.err"

# auto: from a size that misses a target, the search goes on to one that meets it.
"$HWM" remesh "$T/ss/open_tube.off" "$T/t60.off" --base-vertices 60 --levels 2 --json --allow-missed --no-propose > "$T/t60.json"
HD60=$(json "$T/t60.json" "['hd_relative']")
TARGET=$(python3 -c "print($HD60 * 100 * 0.7)")  # percent: 70% of what 60 base vertices reach
"$HWM" remesh "$T/ss/open_tube.off" "$T/t_auto.off" --base-vertices auto --levels 2 --max-hd "$TARGET" --budget 200 --json \
  > "$T/t_auto.json" 2> "$T/t_auto.err"
check "auto finds a base size that meets a tighter HD (exit 0)" test $? -eq 0 -a -s "$T/t_auto.off"
check "auto lists the sizes tried, the last one meeting the targets" python3 -c "
import json; d=json.load(open('$T/t_auto.json')); t=d['tried']
assert d['auto'] and d['targets_met'] and t[-1]['met'] and not any(x['met'] for x in t[:-1]), t
assert [x['base_vertices'] for x in t][:2] == [200, 300] or len(t) == 1, t
assert d['hd_relative'] <= $TARGET / 100, d['hd_relative']"
"$HWM" info "$T/t_auto.off" --json > "$T/t_auto_info.json"
check "the auto output is semiregular with J = 2" test "$(json "$T/t_auto_info.json" "['levels']")" = 2

# --batch: "base_vertices": "auto", the report in the summary; a missed target fails the job unless allowed.
cat > "$T/remesh_job.json" <<EOF
{"input": "$T/ss/open_tube.off", "remesh": {"base_vertices": "auto", "levels": 2, "budget_s": 120}}
EOF
"$HWM" --batch "$T/remesh_job.json" --out "$T/rj" --quiet
check "batch: an auto remesh job runs" test $? -eq 0
check "batch: the summary carries the remesh report" python3 -c "
import json; d=json.load(open('$T/rj/summary.json'))['remesh']
assert d['auto'] and d['targets_met'] and len(d['level_quality']) == 3 and d['analysed_levels'] == 2, d"
cat > "$T/remesh_job2.json" <<EOF
{"input": "$T/ss/open_tube.off", "remesh": {"base_vertices": 60, "levels": 2, "max_hd_relative": 1e-7}}
EOF
"$HWM" --batch "$T/remesh_job2.json" --out "$T/rj2" 2> "$T/rj2.err"
check "batch: a missed target goes on with the best state" test $? -eq 0 -a -s "$T/rj2/summary.json"
check "batch: the warning names the miss" grep -q "warning: the remesh misses HD.*the job goes on" "$T/rj2.err"
cat > "$T/remesh_job3.json" <<EOF
{"input": "$T/ss/open_tube.off", "remesh": {"base_vertices": 60, "levels": 2, "max_hd_relative": 1e-7, "strict": true}}
EOF
"$HWM" --batch "$T/remesh_job3.json" --out "$T/rj3" --quiet 2> "$T/rj3.err"
check "batch: \"strict\": a missed target fails the job" test $? -ne 0
check "batch: the failure names the file and the miss" grep -q "open_tube.off: the remesh at 60 base vertices misses HD" "$T/rj3.err"
