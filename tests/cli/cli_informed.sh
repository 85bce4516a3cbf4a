# Informed extraction through the command line (sourced by run_cli_tests.sh): issue 18.
D="$M/semiregular/wtt_dragon_500_2000_8000_32000.off"
"$HWM" embed "$D" "$T/iw.off" --key inf --robust 0123456789abcdef > /dev/null
"$HWM" attack "$T/iw.off" "$T/is.off" --simplify 0.5 --crop 0.2 --reorder --similarity --precision 7 > /dev/null
"$HWM" extract "$T/is.off" --key inf --expect-robust 0123456789abcdef --json > "$T/ib.json" 2> "$T/ib.err"
check "blind extraction of a decimated mesh still fails with the structure message" \
  grep -q "lost its semiregular structure" "$T/ib.err"
"$HWM" extract "$T/is.off" --key inf --reference "$T/iw.off" --expect-robust 0123456789abcdef --json > "$T/ix.json"
check "extract --reference: exit 0" test $? -eq 0
check "extract --reference: payload intact, correlation 1" python3 -c "import json; r=json.load(open('$T/ix.json'))['robust']; assert r['intact'] and r['correlation'] == 1 and r['erased_edges'] > 0 and r['hypotheses'] >= 1, r"
check "extract --reference: the registration is reported" python3 -c "
import json; g=json.load(open('$T/ix.json'))['registration']
assert g['matched'] and g['rms_residual'] < 0.002 and g['overlap'] > 0.95 and g['erased'] > 0 and g['resampled'] > 0, g
assert len(g['rotation']) == 9 and len(g['translation']) == 3 and 0.4 < g['scale'] < 2.1, g"
"$HWM" extract "$T/is.off" --key wrong --reference "$T/iw.off" --unsmooth 0 > "$T/iwk.txt"
check "extract --reference with a wrong key: no mark, in words" grep -q "no robust mark found with this key" "$T/iwk.txt"
check "extract --reference in words: the registration and the erasures" bash -c "grep -q 'registration: scale' '$T/iwk.txt' && grep -q 'marked edges erased' '$T/iwk.txt'"
# Other tools' operators (issue 40): Open3D's vertex clustering at 1% of the diagonal (a non-manifold result)
# and quadric decimation to 20% through hwm attack, and meshoptimizer's simplifier (gltfpack -si 0.1) on the
# watermarked GLB, each read against the watermarked reference.
"$HWM" attack "$T/iw.off" "$T/io3c.off" --cluster 0.01 --similarity --reorder --precision 7 --seed 5 > /dev/null
"$HWM" extract "$T/io3c.off" --key inf --reference "$T/iw.off" --expect-robust 0123456789abcdef --json > "$T/io3c.json"
check "Open3D vertex clustering 1%: intact" python3 -c "import json; r=json.load(open('$T/io3c.json'))['robust']; assert r['intact'] and r['correlation'] == 1, r"
"$HWM" attack "$T/iw.off" "$T/io3q.off" --quadric 0.2 --similarity --reorder --precision 7 --seed 6 > /dev/null
"$HWM" extract "$T/io3q.off" --key inf --reference "$T/iw.off" --expect-robust 0123456789abcdef --json > "$T/io3q.json"
check "Open3D quadric decimation to 20%: intact" python3 -c "import json; r=json.load(open('$T/io3q.json'))['robust']; assert r['intact'] and r['correlation'] == 1, r"
"$HWM" embed "$D" "$T/iw.glb" --key inf --robust 0123456789abcdef > /dev/null 2>&1
gltfpack -i "$T/iw.glb" -o "$T/igp.glb" -si 0.1 -noq > /dev/null 2>&1
"$HWM" extract "$T/igp.glb" --key inf --reference "$T/iw.off" --expect-robust 0123456789abcdef --json > "$T/igp.json"
check "meshoptimizer's simplifier to 10% (gltfpack -si 0.1): intact" python3 -c "import json; j=json.load(open('$T/igp.json')); r=j['robust']; assert r['intact'] and r['correlation'] == 1, r; assert j['registration']['resampled_by_ray'] > 0, j['registration']"
# Another shape is refused: exit 1, the residual in the message, no payload. The 307-vertex elephant (RMS
# residual 1.8% against the dragon; its 4,882-vertex subdivision reads 1.5% and took 24 s under the sanitizers).
"$HWM" extract "$M/semiregular/neuralsubdiv_cartoon_elephant_001_subd0.obj" --key inf --reference "$T/iw.off" > "$T/im.txt" 2> "$T/im.err"
check "another shape: exit 1" test $? -eq 1
check "another shape: the suspect does not match the reference" grep -q "the suspect does not match the reference" "$T/im.err"
check "another shape: no payload printed" test ! -s "$T/im.txt"
"$HWM" extract "$T/is.off" --key inf --reference "$T/missing.off" 2> "$T/imiss.err"
check "a missing reference is named" grep -q "missing.off" "$T/imiss.err"
"$HWM" extract "$T/is.off" --key inf --reference "$M/irregular/npm_bunny.obj" 2> "$T/iirr.err"
check "an irregular reference is refused, named" grep -q "npm_bunny.obj" "$T/iirr.err"
# --batch: a job that names a reference reads its input as a suspect; a job that embeds reads its
# connectivity attacks informed against its own watermarked mesh.
cat > "$T/ijob.json" <<JOB
{"input": "$T/is.off", "reference": "$D", "key": "inf", "embed": {}, "renders": []}
JOB
env -u DISPLAY "$HWM" --batch "$T/ijob.json" --out "$T/ibatch" --quiet
check "batch with a reference exits 0" test $? -eq 0
check "batch: the suspect read against the original as the reference is intact" python3 -c "import json; d=json.load(open('$T/ibatch/summary.json')); assert d['informed']['registration']['matched'] and d['informed']['robust']['intact'], d.get('informed')"
cat > "$T/ijob2.json" <<JOB
{"input": "$D", "key": "inf", "embed": {"robust": "0123456789abcdef"}, "metrics": false, "renders": [],
 "attacks": [{"name": "half", "simplify": 0.5, "similarity": true, "reorder": true}]}
JOB
env -u DISPLAY "$HWM" --batch "$T/ijob2.json" --out "$T/ibatch2" --quiet
check "batch: a decimated attack is read informed, correlation 1" python3 -c "import json; a=json.load(open('$T/ibatch2/summary.json'))['attacks'][0]; assert a['informed']['robust']['correlation'] == 1 and a['informed']['robust']['intact'], a.get('informed')"
