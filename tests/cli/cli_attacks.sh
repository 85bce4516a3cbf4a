# hwm attack / metrics / eval / --batch (sourced by run_cli_tests.sh)
B="$M/semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off"
"$HWM" embed "$B" "$T/marked.off" --key k --robust c0ffee0123456789 --fragile --max-levels 4 > /dev/null
check "embed for the attack tests" test $? -eq 0
"$HWM" attack "$T/marked.off" "$T/n1.off" --noise 0.0025 --seed 4 > /dev/null
"$HWM" attack "$T/marked.off" "$T/n2.off" --noise 0.0025 --seed 4 > /dev/null
check "attack: same seed, same bytes" cmp -s "$T/n1.off" "$T/n2.off"
"$HWM" attack "$T/marked.off" "$T/n3.off" --noise 0.0025 --seed 5 > /dev/null
check "attack: another seed, other bytes" bash -c "! cmp -s '$T/n1.off' '$T/n3.off'"
"$HWM" attack "$T/marked.off" "$T/l.off" --local-pull 0.02 --center 4165 --radius 0.1 --region-out "$T/region.txt" --json > "$T/attack.json"
check "attack --json region count" test "$(json "$T/attack.json" "['region_vertices']")" -gt 10
check "attack --region-out lists the region" test "$(wc -l < "$T/region.txt")" -gt 10
"$HWM" attack "$T/marked.off" "$T/x.off" > /dev/null 2> "$T/err.txt"
check "attack without an attack exits non-zero" test $? -ne 0
"$HWM" attack "$T/marked.off" "$T/x.off" --local-noise 0.01 --center 99999999 --radius 0.1 > /dev/null 2> "$T/err.txt"
check "attack with a bad centre names it" grep -q -- "--center 99999999 is out of range" "$T/err.txt"
"$HWM" attack "$T/marked.off" "$T/x.off" --noise -2 > /dev/null 2> "$T/err.txt"
check "a negative noise is refused by name, not taken for no attack" grep -q -- "--noise and --local-noise must not be negative" "$T/err.txt"
"$HWM" attack "$T/marked.off" "$T/x.off" --crop -0.5 > /dev/null 2> "$T/err.txt"
check "a negative crop is refused by name" grep -q -- "--crop takes a fraction" "$T/err.txt"
"$HWM" attack "$T/marked.off" "$T/marked.off" --noise 0.001 > /dev/null 2> "$T/err.txt"
check "attack refuses to overwrite its input" grep -q "refusing to overwrite" "$T/err.txt"
"$HWM" attack "$T/marked.off" "$T/s30.off" --smooth 30 > /dev/null
"$HWM" extract "$T/s30.off" --key k --max-levels 4 --expect-robust c0ffee0123456789 --json > "$T/s30.json"
check "extract after 30 smoothing iterations: intact" test "$(json "$T/s30.json" "['robust']['intact']")" = True
check "extract after 30 smoothing iterations: smoothing undone" test "$(json "$T/s30.json" "['robust']['smoothing_undone']")" -gt 0
check "extract reports its false-positive bound: hypotheses x 2^-40, below 1e-9" python3 -c "import json; r=json.load(open('$T/s30.json'))['robust']; assert r['hypotheses'] > 1 and r['check_bits'] == 40 and abs(r['false_positive_bound'] - r['hypotheses'] * 2**-40) < 1e-20 and r['false_positive_bound'] < 1e-9, r"
"$HWM" extract "$T/s30.off" --key k --max-levels 4 --expect-robust c0ffee0123456789 > "$T/s30.txt"
check "extract text says what was undone" grep -q "intact (after undoing [0-9]* smoothing iterations)" "$T/s30.txt"
"$HWM" extract "$T/s30.off" --key k --max-levels 4 --expect-robust c0ffee0123456789 --unsmooth 0 --json > "$T/s30off.json"
check "extract --unsmooth 0 after smoothing: not intact" test "$(json "$T/s30off.json" "['robust']['intact']")" = False
"$HWM" extract "$T/s30.off" --key k --max-levels 4 --unsmooth-lambda 0.7 > /dev/null 2> "$T/err.txt"
check "extract --unsmooth-lambda out of range is an error" grep -q -- "--unsmooth-lambda must be a number in (0, 0.5), not 0.7" "$T/err.txt"
"$HWM" attack "$T/marked.off" "$T/crop.off" --crop 0.2 > /dev/null
"$HWM" extract "$T/crop.off" --key k --max-levels 4 > /dev/null 2> "$T/err.txt"
check "extract after a crop exits non-zero" test $? -ne 0
check "extract after a crop says the structure is lost" grep -q "lost its semiregular structure" "$T/err.txt"
"$HWM" verify "$T/l.off" --key k --max-levels 4 --json > "$T/verify.json"
check "verify flags the pulled region" test "$(json "$T/verify.json" "['fragile']['invalid_vertices']")" -gt 10

"$HWM" metrics "$B" "$T/n1.off" --json > "$T/metrics.json"
for f in hd mrms rms_ab rms_ba mean_ab mean_ba bbox_diagonal msdm; do
  check "metrics --json has $f" python3 -c "import json; d=json.load(open('$T/metrics.json')); assert '$f' in d and d['$f'] >= 0"
done
"$HWM" metrics "$B" "$T/crop.off" --json > "$T/metrics_crop.json"
check "metrics without shared connectivity has no msdm" python3 -c "import json; assert 'msdm' not in json.load(open('$T/metrics_crop.json'))"
"$HWM" metrics "$B" "$T/n1.off" --sampling dense > /dev/null 2> "$T/err.txt"
check "metrics rejects an unknown sampling" grep -q "metro or area" "$T/err.txt"

# 10 smoothing hypotheses instead of 50: this checks the command and its files (the grid has its own tests).
"$HWM" eval "$B" --key k --max-levels 4 --unsmooth 10 --out "$T/eval" --roc-runs 4 --no-benchmark --no-informed --no-compare --quiet > /dev/null
check "eval exits 0" test $? -eq 0
for f in results.csv results.json results.md roc.csv roc.png; do check "eval writes $f" test -s "$T/eval/$f"; done
check "eval table has the noise rows" grep -q "0.25% (5 seeds)" "$T/eval/results.md"
check "eval: no attack keeps correlation 1" test "$(json "$T/eval/results.json" "['watermark']['correlation']")" = 1.0

cat > "$T/job.json" <<JOB
{"input": "$(realpath "$B")", "key": "k", "params": {"max_levels": 4},
 "embed": {"robust": "c0ffee0123456789", "fragile": true},
 "attacks": [{"name": "local", "local-noise": 0.002, "center": 4165, "radius": 0.15}],
 "renders": [{"file": "heat.png", "version": "watermarked", "map": "total", "width": 200, "height": 150},
             {"file": "auth.png", "version": "local", "map": "authentication", "width": 200, "height": 150}]}
JOB
env -u DISPLAY "$HWM" --batch "$T/job.json" --out "$T/batch" --quiet
check "batch exits 0 without DISPLAY" test $? -eq 0
check "batch writes non-empty PNGs" test -s "$T/batch/heat.png" -a -s "$T/batch/auth.png"
check "batch summary localisation" python3 -c "import json; d=json.load(open('$T/batch/summary.json')); assert d['attacks'][0]['localisation']['tpr'] > 0.9"
cat > "$T/job_msdm.json" <<JOB
{"input": "$(realpath "$B")", "key": "k", "params": {"max_levels": 4}, "msdm": true,
 "embed": {"robust": "c0ffee0123456789", "fragile": true},
 "attacks": [{"name": "noisy", "noise": 0.0025, "seed": 3}],
 "renders": [{"file": "msdm.png", "version": "noisy", "map": "msdm", "width": 200, "height": 150}]}
JOB
env -u DISPLAY "$HWM" --batch "$T/job_msdm.json" --out "$T/batch_msdm" --quiet
check "batch with msdm exits 0" test $? -eq 0
check "batch msdm: MSDM and MSDM2 of the watermarked mesh in (0, 1)" python3 -c "import json; m=json.load(open('$T/batch_msdm/summary.json'))['watermarked']['metrics']; assert 0 < m['msdm'] < 1 and 0 < m['msdm2'] < 1, m"
check "batch msdm: the noisy copy is further than the watermarked one" python3 -c "import json; d=json.load(open('$T/batch_msdm/summary.json')); assert d['attacks'][0]['metrics']['msdm'] > d['watermarked']['metrics']['msdm']"
check "batch msdm: renders the local MSDM map" test -s "$T/batch_msdm/msdm.png"
check "batch without msdm reports none" python3 -c "import json; assert 'msdm' not in json.load(open('$T/batch/summary.json'))['watermarked']['metrics']"
sed 's/"msdm": true,//' "$T/job_msdm.json" > "$T/job_nomsdm.json"
env -u DISPLAY "$HWM" --batch "$T/job_nomsdm.json" --out "$T/batch_nomsdm" --quiet 2> "$T/err.txt"
check "batch msdm map without msdm exits non-zero" test $? -ne 0
check "batch msdm map error says what to set" grep -q 'needs "msdm": true' "$T/err.txt"
for job in "$(dirname "$0")"/../../examples/*.json; do
  env -u DISPLAY "$HWM" --batch "$job" --out "$T/example_$(basename "$job" .json)" --quiet
  check "example $(basename "$job") runs headless" test $? -eq 0
  check "example $(basename "$job") writes PNGs" bash -c "ls '$T'/example_$(basename "$job" .json)/*.png > /dev/null && ! find '$T'/example_$(basename "$job" .json) -name '*.png' -empty | grep -q ."
done
check "demo summary.json under 100 KB, the long lists beside it" python3 -c "
import json, os
d = '$T/example_demo'; size = os.path.getsize(d + '/summary.json'); s = json.load(open(d + '/summary.json'))
assert size < 100000, size
lists = json.load(open(d + '/' + s['lists_file']))
ids = s['attacks'][1]['extraction']['fragile']['invalid_vertex_ids']
assert ids['count'] == len(lists[ids['list']]) > 0, ids"
echo '{"input": "nope.off", "bogus": 1}' > "$T/bad.json"
env -u DISPLAY "$HWM" --batch "$T/bad.json" --out "$T/bad" > /dev/null 2> "$T/err.txt"
check "batch with an unknown field exits non-zero" test $? -ne 0
check "batch error names the field" grep -q 'unknown job field "bogus"' "$T/err.txt"
cp "$B" "$T/in.off"
echo "{\"input\": \"$T/in.off\", \"key\": \"k\", \"params\": {\"max_levels\": 4}, \"embed\": {\"fragile\": true}, \"save_watermarked\": \"in.off\"}" > "$T/over.json"
env -u DISPLAY "$HWM" --batch "$T/over.json" --out "$T" --quiet 2> "$T/err.txt"
check "batch refuses to save over its input" grep -q "refusing to overwrite" "$T/err.txt"
check "batch left the input intact" cmp -s "$B" "$T/in.off"

# The plain commands with no level flag: hwm embed chooses J (the bunny's level 6 has 12 edges, too few for 64
# robust bits: J = 4 of 6) and hwm extract finds it; a wrong key is told "no mark found", not the deepest
# level's noise.
"$HWM" embed "$B" "$T/plain.off" --key secret --robust c0ffee0123456789 --hc-text "licence 42" --fragile --json > "$T/plain_embed.json"
check "plain embed exits 0 with no level flag" test $? -eq 0
check "plain embed says J was chosen" test "$(json "$T/plain_embed.json" "['levels_chosen']")" = automatic
"$HWM" extract "$T/plain.off" --key secret --json > "$T/plain_x.json"
check "plain extract finds the embedding's J" test "$(json "$T/plain_x.json" "['levels']")" = "$(json "$T/plain_embed.json" "['levels']")"
check "plain extract: robust intact" test "$(json "$T/plain_x.json" "['robust']['intact']")" = True
check "plain extract: high-capacity text back" test "$(json "$T/plain_x.json" "['high_capacity']['text']")" = "licence 42"
"$HWM" extract "$T/plain.off" --key secret > "$T/plain_x.txt"
check "plain extract prints the text" grep -q "high-capacity: intact, 10 bytes: licence 42" "$T/plain_x.txt"
"$HWM" extract "$T/plain.off" --key wrong --json > "$T/plain_w.json"
check "a wrong key finds no mark" test "$(json "$T/plain_w.json" "['found']")" = False
"$HWM" extract "$T/plain.off" --key wrong > "$T/plain_w.txt"
check "a wrong key is told so" grep -q "no robust mark found with this key at any J" "$T/plain_w.txt"
check "no garbage length field is quoted" bash -c "! grep -q 'length field' '$T/plain_w.txt'"
# A text copyright comes back as text (8 bytes: the 64 robust bits), and a binary high-capacity payload is
# given as hex only (its invalid UTF-8 used to make --json fail in the JSON writer).
"$HWM" embed "$B" "$T/text.off" --key secret --robust-text "(c) ACME" --hc-text "licence 42" --fragile > /dev/null
"$HWM" extract "$T/text.off" --key secret --json > "$T/text_x.json"
check "the robust text comes back as text" test "$(json "$T/text_x.json" "['robust']['text']")" = "(c) ACME"
"$HWM" extract "$T/text.off" --key secret > "$T/text_x.txt"
check "plain extract prints the robust text" grep -q "intact, as text: (c) ACME" "$T/text_x.txt"
printf '\xff\xfe\x80abc' > "$T/binary.dat"
"$HWM" embed "$B" "$T/binary.off" --key secret --hc-file "$T/binary.dat" > /dev/null
"$HWM" extract "$T/binary.off" --key secret --json > "$T/binary_x.json"
check "a binary payload extracts as JSON (exit 0)" test $? -eq 0
check "a binary payload is given as hex" test "$(json "$T/binary_x.json" "['high_capacity']['hex']")" = fffe80616263
check "a binary payload has no text" test "$(json "$T/binary_x.json" "['high_capacity'].get('text')")" = None
# Issue 37: the robust frame says the payload's length and kind, so any length that fits comes back (a
# 13-character text, 104 bits, in a frame of 136), as text; a hex payload comes back as hex, not as text.
"$HWM" embed "$B" "$T/long.off" --key secret --robust-text "(c) ACME 2026" --hc-text "licence 42" --fragile --json > "$T/long_e.json"
check "a 13-character robust text embeds with no level flag" test "$(json "$T/long_e.json" "['robust']['frame_bits']")" = 136
"$HWM" extract "$T/long.off" --key secret --json > "$T/long_x.json"
check "the 13-character robust text comes back as text" test "$(json "$T/long_x.json" "['robust']['text']")" = "(c) ACME 2026"
check "its kind is text" test "$(json "$T/long_x.json" "['robust']['kind']")" = text
check "the high-capacity text beside it" test "$(json "$T/long_x.json" "['high_capacity']['text']")" = "licence 42"
"$HWM" extract "$T/long.off" --key wrong --json > "$T/long_w.json"
check "a wrong key reads neither" test "$(json "$T/long_w.json" "['found']")" = False
check "a wrong key's bound counts every length and J" python3 -c "import json; r=json.load(open('$T/long_w.json'))['robust']; assert r['hypotheses'] > 408 and r['false_positive_bound'] < 1e-7, r"
"$HWM" extract "$T/long.off" --key secret --expect-robust 2863292041434d452032303236 --json > "$T/long_c.json"
check "--expect-robust: correlation 1 on the payload bits" test "$(json "$T/long_c.json" "['robust']['correlation']")" = 1.0
check "hex comes back as hex" bash -c "'$HWM' extract '$T/plain.off' --key secret --json | python3 -c \"import json,sys; r=json.load(sys.stdin)['robust']; assert r['kind']=='hex' and r['bits']=='c0ffee0123456789' and 'text' not in r, r\""
check "--robust-text of 64 bytes is refused by name" bash -c "! '$HWM' embed '$B' '$T/x.off' --key k --robust-text \"\$(printf 'a%.0s' {1..64})\" 2> '$T/long_err.txt' && grep -q 'text up to 63 bytes' '$T/long_err.txt'"
# The paper's scheme keeps its fixed, unframed 64 bits.
"$HWM" embed "$B" "$T/paper.off" --key secret --robust 0123456789abcdef --paper --max-levels 4 > /dev/null
check "--paper: 64 bits unframed" bash -c "'$HWM' extract '$T/paper.off' --key secret --paper --max-levels 4 --expect-robust 0123456789abcdef --json | python3 -c \"import json,sys; r=json.load(sys.stdin)['robust']; assert r['ber']==0 and r['frame_bits'] is None and r['payload_bits']==64, r\""
# Every storage option's untouched output, and its float32 re-save, verifies with no flag (the tolerance
# class is found by trying them). The float32 PLY is written by tests/cli/resave.py, not by hwm.
for opt in "" "--precision 5" "--precision 6" "--precision 7" "--storage float32" "--storage digits:6" "--storage decimals:5" "--fragile-tolerance 2e-5"; do
  "$HWM" embed "$B" "$T/st.off" --key store --fragile $opt > /dev/null
  check "plain verify, untouched ($opt)" bash -c "'$HWM' verify '$T/st.off' --key store --json | python3 -c \"import json,sys; f=json.load(sys.stdin)['fragile']; assert f['invalid_vertices']==0, f['invalid_vertices']\""
  /usr/bin/python3 "$(dirname "${BASH_SOURCE[0]}")/resave.py" float32 "$T/st.off" "$T/st32.ply"
  check "plain verify, float32 PLY ($opt)" bash -c "'$HWM' verify '$T/st32.ply' --key store --json | python3 -c \"import json,sys; f=json.load(sys.stdin)['fragile']; assert f['invalid_vertices']==0, f['invalid_vertices']\""
done
"$HWM" embed "$B" "$T/st.off" --key store --fragile --precision 6 > /dev/null
"$HWM" verify "$T/st.off" --key store > "$T/st_v.txt"
check "verify says where the steps came from" grep -q "found by trying every tolerance class" "$T/st_v.txt"
# Issue 37: --batch (and the viewer, through the same session functions) read what the plain commands read.
cat > "$T/same.json" <<JOB
{"input": "$B", "output_dir": "$T/same_out", "key": "same readings",
 "embed": {"robust": "c0ffee0123456789abcd", "hc_text": "licence 42", "fragile": true},
 "save_watermarked": "w.off"}
JOB
"$HWM" --batch "$T/same.json" --quiet > /dev/null 2>&1
check "the batch job runs" test -f "$T/same_out/summary.json"
"$HWM" extract "$T/same_out/w.off" --key "same readings" --json > "$T/same_x.json"
check "batch and plain extract give the same readings" python3 -c "
import json
b = json.load(open('$T/same_out/summary.json'))['watermarked']
c = json.load(open('$T/same_x.json'))
for k in ('bits', 'intact', 'kind', 'frame_bits'): assert b['robust'][k] == c['robust'][k], (k, b['robust'][k], c['robust'][k])
assert b['levels'] == c['levels'] and b['high_capacity']['text'] == c['high_capacity']['text'] == 'licence 42'
assert b['fragile']['invalid_vertices'] == c['fragile']['invalid_vertices'] == 0
assert c['robust']['bits'] == 'c0ffee0123456789abcd' and c['robust']['intact']"
