# Real assets (issue 39): glTF / GLB with UV seams, split normals, an embedded PNG, several primitives and
# meshes, animations and extensions; textured OBJ; coloured PLY (ASCII and binary); soups; Draco written by
# draco_transcoder and by hwm; gltfpack's simplification for the informed route; assimp as another reader
# and writer. The assets are made by tests/cli/make_assets.py from a shared mesh, not by hwm.
D="$(cd "$(dirname "$0")" && pwd)"
A="$T/assets"
python3 "$D/make_assets.py" "$M/semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off" "$A"
K=(--key 7)
MARKS=(--robust-text "(c) ACME" --hc-text "owner ACME 2026" --fragile)
intact_all() {  # FILE: blind robust and high-capacity intact, 0 fragile flags
  "$HWM" extract "$1" "${K[@]}" --json > "$T/x.json" 2>/dev/null &&
    [[ $(json "$T/x.json" "['robust']['intact']") == True && $(json "$T/x.json" "['robust']['text']") == "(c) ACME" &&
       $(json "$T/x.json" "['high_capacity']['intact']") == True && $(json "$T/x.json" "['fragile']['invalid_vertices']") == 0 ]]
}
robust_intact() {  # FILE [ARGS...]: robust intact, as text
  local f="$1"; shift
  "$HWM" extract "$f" "${K[@]}" "$@" --json > "$T/x.json" 2>/dev/null &&
    [[ $(json "$T/x.json" "['robust']['intact']") == True && $(json "$T/x.json" "['robust']['text']") == "(c) ACME" ]]
}

# hwm info lists the scene: 3 primitives, the largest semiregular one read, the seam copies welded.
"$HWM" info "$A/model.glb" --json > "$T/i.json"
check "assets: info lists the GLB's 3 primitives and reads the model's" \
  test "$(python3 -c "import json; d=json.load(open('$T/i.json')); print(d['primitive_read'], len(d['primitives']))")" = "0 3"
check "assets: info welds the GLB's seam copies into the semiregular surface" \
  test "$(json "$T/i.json" "['file_vertices']") $(json "$T/i.json" "['vertices']") $(json "$T/i.json" "['semiregular']")" = "24868 16386 True"
check "assets: info --primitive 2 reads the box" test "$("$HWM" info "$A/model.glb" --primitive 2 --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["vertices"])')" = 8

# GLB in, GLB out: only POSITION (and its min/max) changes; all three marks read.
cp "$A/model.glb" "$T/before.glb"
check "assets: embed a textured GLB with all three marks" bash -c "'$HWM' embed '$A/model.glb' '$T/m.glb' --key 7 --robust-text '(c) ACME' --hc-text 'owner ACME 2026' --fragile --json > '$T/e.json'"
check "assets: the GLB embed keeps the file and says so" test "$(json "$T/e.json" "['file_kept']") $(json "$T/e.json" "['welded_copies']")" = "True 8482"
check "assets: GLB output: every accessor but POSITION, the indices, materials, image bytes identical" \
  python3 "$D/gltf_compare.py" "$A/model.glb" "$T/m.glb" --positions-moved
check "assets: GLB output: robust and high-capacity intact, 0 fragile flags" intact_all "$T/m.glb"
check "assets: the input GLB is untouched" cmp -s "$A/model.glb" "$T/before.glb"
check "assets: the seams stay closed (the output welds to the same surface)" \
  test "$("$HWM" info "$T/m.glb" --json | python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["vertices"], d["boundary_loops"])')" = "16386 0"

# .gltf with model.bin and texture.png, written into another folder: .bin beside it, the image copied.
mkdir -p "$T/out"
"$HWM" embed "$A/model.gltf" "$T/out/m.gltf" "${K[@]}" "${MARKS[@]}" > /dev/null 2>&1
check "assets: .gltf output: its .bin and the texture beside it" test -s "$T/out/m.bin" -a -s "$T/out/texture.png"
check "assets: .gltf output keeps every accessor but POSITION" python3 "$D/gltf_compare.py" "$A/model.gltf" "$T/out/m.gltf" --positions-moved
check "assets: .gltf output reads all three marks" intact_all "$T/out/m.gltf"
"$HWM" embed "$A/model.gltf" "$T/out/m2.glb" "${K[@]}" "${MARKS[@]}" > /dev/null 2>&1
check "assets: .gltf in, .glb out (image embedded as before, buffer in the BIN chunk)" python3 "$D/gltf_compare.py" "$A/model.gltf" "$T/out/m2.glb" --positions-moved

# Textured OBJ and coloured PLYs: every byte but the coordinates.
"$HWM" embed "$A/model.obj" "$T/m.obj" "${K[@]}" "${MARKS[@]}" > /dev/null 2>&1
check "assets: OBJ output: vt, vn, v/vt/vn faces, groups, s, mtllib/usemtl lines identical" python3 "$D/asset_compare.py" "$A/model.obj" "$T/m.obj"
check "assets: OBJ output reads all three marks" intact_all "$T/m.obj"
for f in colored colored_bin; do
  "$HWM" embed "$A/$f.ply" "$T/m_$f.ply" "${K[@]}" "${MARKS[@]}" > /dev/null 2>&1
  check "assets: $f.ply output: normals, colours, quality, face flags and the extra element unchanged" python3 "$D/asset_compare.py" "$A/$f.ply" "$T/m_$f.ply"
  check "assets: $f.ply output reads all three marks" intact_all "$T/m_$f.ply"
done
check "assets: a binary float PLY says its coordinates were rounded to float32" \
  bash -c "'$HWM' embed '$A/colored_bin.ply' '$T/m3.ply' --key 7 --robust-text x | grep -q 'rounded to float32'"
check "assets: OBJ to OFF says what the OFF does not carry" \
  bash -c "'$HWM' embed '$A/model.obj' '$T/m.off' --key 7 --robust-text x | grep -q 'not carried by .*vt'"

# Soups: the marked GLB's triangles with every split vertex kept, and fully unwelded; assimp's export of the
# whole scene (three components in one OBJ).
python3 "$D/gltf_soup.py" "$T/m.glb" "$T/seams.obj"
python3 "$D/gltf_soup.py" "$T/m.glb" "$T/soup.ply" --unwelded
check "assets: the GLB's triangles as an OBJ with the seam copies: blind robust intact" robust_intact "$T/seams.obj"
check "assets: a fully unwelded PLY soup: blind robust intact" robust_intact "$T/soup.ply"
check "assets: --no-weld reads the soup apart (not semiregular)" \
  bash -c "! '$HWM' extract '$T/soup.ply' --key 7 --no-weld > /dev/null 2>&1"
if command -v assimp > /dev/null; then
  assimp export "$T/m.glb" "$T/assimp.obj" > /dev/null 2>&1
  check "assets: assimp's OBJ of the whole scene: read on its largest semiregular component, robust intact" robust_intact "$T/assimp.obj"
  check "assets: ... and says which component it read" test "$(json "$T/x.json" "['component']['components']")" = 3
fi

# Draco: a pipeline tool's 14-bit Draco GLB reads; hwm's own Draco output reads in draco_decoder and assimp.
if command -v draco_transcoder > /dev/null; then
  draco_transcoder -i "$T/m.glb" -o "$T/draco14.glb" -qp 14 > /dev/null 2>&1
  check "assets: draco_transcoder's 14-bit Draco GLB: robust intact" robust_intact "$T/draco14.glb"
  "$HWM" embed "$A/model.glb" "$T/hd.glb" "${K[@]}" --robust-text "(c) ACME" --draco-bits 14 > "$T/hd.txt" 2>&1
  check "assets: --draco-bits 14 writes a Draco GLB smaller than the input" \
    python3 -c "import os,sys; sys.exit(not os.path.getsize('$T/hd.glb') < os.path.getsize('$A/model.glb') / 2)"
  check "assets: hwm's Draco GLB reads back, robust intact" robust_intact "$T/hd.glb"
  python3 "$D/gltf_soup.py" "$T/hd.glb" x --draco-view "$T/hd.drc"
  check "assets: hwm's Draco data decodes in draco_decoder" draco_decoder -i "$T/hd.drc" -o "$T/hd_dec.obj"
  check "assets: ... with every triangle" test "$(grep -c '^f ' "$T/hd_dec.obj")" = 32768
  if command -v assimp > /dev/null; then
    check "assets: assimp reads hwm's Draco GLB" bash -c "assimp info '$T/hd.glb' 2>&1 | grep -q 'Faces: *32782'"
  fi
fi

# The informed route on glTF: gltfpack's simplification to 25% (quantized positions, and -noq), the marked
# GLB as the reference.
if command -v gltfpack > /dev/null; then
  for q in "" -noq; do
    gltfpack -i "$T/m.glb" -o "$T/gp$q.glb" -si 0.25 $q > /dev/null 2>&1
    check "assets: gltfpack -si 0.25 $q: informed robust intact against the marked GLB" robust_intact "$T/gp$q.glb" --reference "$T/m.glb"
  done
fi

# An attack that only moves points keeps the asset; one that changes the connectivity says what it dropped.
"$HWM" attack "$T/m.glb" "$T/noisy.glb" --noise 0.001 --seed 3 > /dev/null 2>&1
check "assets: a noise attack on a GLB keeps every accessor but POSITION" python3 "$D/gltf_compare.py" "$T/m.glb" "$T/noisy.glb" --positions-moved
check "assets: a simplification of a GLB says the output holds the mesh alone" \
  bash -c "'$HWM' attack '$T/m.glb' '$T/simp.glb' --simplify 0.5 | grep -q 'holds the mesh alone'"

# Bad input: a named error, a non-zero exit, nothing written.
head -c 3000 "$A/model.glb" > "$T/cut.glb"
check "assets: a truncated GLB is a named error" bash -c "'$HWM' info '$T/cut.glb' 2>&1 | grep -q 'cut.glb: '; test \${PIPESTATUS[0]} -ne 0"
check "assets: --primitive out of range is a named error" \
  bash -c "! '$HWM' embed '$A/model.glb' '$T/p.glb' --key 7 --robust-text x --primitive 9 2> '$T/err' && grep -q 'the file has 3 primitives' '$T/err' && test ! -e '$T/p.glb'"
check "assets: --primitive 1 (two triangles) is refused as too small to mark" bash -c "! '$HWM' embed '$A/model.glb' '$T/p.glb' --key 7 --robust-text x --primitive 1 > /dev/null 2>&1 && test ! -e '$T/p.glb'"
check "assets: --draco-bits with an OBJ output is refused" bash -c "! '$HWM' embed '$A/model.obj' '$T/d.obj' --key 7 --robust-text x --draco-bits 12 > /dev/null 2>&1 && test ! -e '$T/d.obj'"

# hwm remesh on a textured GLB (an irregular elephant): UVs, normals, colours carried through the map,
# vertices split where the input's UV seams run, materials and images kept.
python3 "$D/make_assets.py" "$M/irregular/cgal_elephant.off" "$T/eleph" > /dev/null
"$HWM" remesh "$T/eleph/model.glb" "$T/eleph/r.glb" --base-vertices 300 --levels 3 --json > "$T/r.json" 2>/dev/null
check "assets: remesh of a textured GLB writes a GLB and says what it carried" \
  bash -c "grep -q 'carried onto the remesh: COLOR_0, NORMAL, TEXCOORD_0' '$T/r.json'"
python3 -c "
import sys, struct, json
sys.path.insert(0, '$D')
from gltf_compare import load, elements, image_bytes
A, ab, af = load('$T/eleph/model.glb'); B, bb, bf = load('$T/eleph/r.glb')
p = B['meshes'][0]['primitives'][0]
n = B['accessors'][p['attributes']['POSITION']]['count']
def wide(doc, bufs):  # faces whose corners' u differ by more than half the texture: across a seam
    p = doc['meshes'][0]['primitives'][0]
    uv = [struct.unpack('<2f', e) for e in elements(doc, bufs, p['attributes']['TEXCOORD_0'])]
    fmt = {5123: '<H', 5125: '<I'}[doc['accessors'][p['indices']]['componentType']]
    idx = [struct.unpack(fmt, e)[0] for e in elements(doc, bufs, p['indices'])]
    return len(uv), sum(1 for i in range(0, len(idx), 3) if max(abs(uv[idx[i + a]][0] - uv[idx[i + b]][0]) for a in range(3) for b in range(3)) > 0.5)
nuv, wide_b = wide(B, bb)
_, wide_a = wide(A, ab)
# Without the seam split some 500 of the 38,912 faces span the seam; the input's 5,558 faces hold 4 such
# faces near the map's poles, where a spherical map's u turns around.
ok = (nuv == n and A['materials'] == B['materials'] and A['textures'] == B['textures']
      and image_bytes(A, ab, af, 0) == image_bytes(B, bb, bf, 0) and wide_b <= 3 * wide_a + 5 and len(B['meshes']) == 2)
print('uv per vertex', nuv == n, 'faces across the seam: input', wide_a, 'remesh', wide_b)
sys.exit(0 if ok else 1)
" > "$T/r.txt" 2>&1
check "assets: remeshed GLB keeps materials and image bytes, UVs split along the seam (no face spans it)" test $? -eq 0
check "assets: the remeshed GLB is semiregular at J = 3" \
  test "$("$HWM" info "$T/eleph/r.glb" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["levels"] >= 3)')" = True

# The viewer on a GLB, through its widgets: the texture map, Embed, Save of the watermarked copy as a GLB.
if command -v xvfb-run > /dev/null; then
  cat > "$T/gui.json" <<JSON
[{"action": "open", "file": "$A/model.glb"}, {"action": "view", "map": "texture"},
 {"action": "type_text", "widget": "key", "text": "7", "enter": true},
 {"action": "payload", "text": "(c) ACME"}, {"action": "click", "widget": "Embed"},
 {"action": "view", "left": "watermarked", "map": "texture"},
 {"action": "save", "version": "watermarked", "file": "$T/viewer.glb"}, {"action": "quit"}]
JSON
  XDG_CONFIG_HOME="$T/cfg" timeout 600 xvfb-run -a -s '-screen 0 1280x800x24' "$HWM" --script "$T/gui.json" --script-report "$T/gui_report.json" > "$T/gui.log" 2>&1
  check "assets: the viewer shows a GLB's texture map on the watermarked copy" \
    test "$(python3 -c "import json; d=json.load(open('$T/gui_report.json')); print(d['view']['map'], d['shown']['left_version'], any('texture map' in e for e in d['events']))")" = "texture watermarked True"
  check "assets: the viewer's Save writes the GLB with every accessor but POSITION kept" python3 "$D/gltf_compare.py" "$A/model.glb" "$T/viewer.glb" --positions-moved
  check "assets: the viewer's saved GLB reads intact (the typed key, the payload field's text as high-capacity)" \
    bash -c "'$HWM' extract '$T/viewer.glb' --key 7 --json | python3 -c 'import json,sys; d=json.load(sys.stdin); sys.exit(not (d[\"robust\"][\"intact\"] and d[\"high_capacity\"].get(\"text\") == \"(c) ACME\"))'"
fi

# Never over an input: a .gltf output whose .bin name is the input's own buffer, an image name that holds
# another file in the destination folder.
mkdir -p "$T/col" "$T/col2"
sed 's/"model.bin"/"b.bin"/' "$A/model.gltf" > "$T/col/a.gltf"
cp "$A/model.bin" "$T/col/b.bin"; cp "$A/texture.png" "$T/col/"
cp "$T/col/b.bin" "$T/col/b.before"
"$HWM" embed "$T/col/a.gltf" "$T/col/b.gltf" --key 7 --robust-text x > /dev/null 2>&1
check "assets: a .gltf output never writes over the input's buffer (b.gltf beside a.gltf -> b.bin writes b_1.bin)" \
  bash -c "cmp -s '$T/col/b.bin' '$T/col/b.before' && test -s '$T/col/b_1.bin' && grep -q b_1.bin '$T/col/b.gltf'"
printf 'not the texture' > "$T/col2/texture.png"
"$HWM" embed "$T/col/a.gltf" "$T/col2/n.gltf" --key 7 --robust-text x > "$T/col2.txt" 2>&1
check "assets: an image name holding another file gets a copy of its own, said in a note" \
  bash -c "grep -q 'holds another image' '$T/col2.txt' && test \"\$(cat '$T/col2/texture.png')\" = 'not the texture' && python3 '$D/gltf_compare.py' '$T/col/a.gltf' '$T/col2/n.gltf' --positions-moved > /dev/null"
check "assets: --primitive -1 and --primitive on a PLY are refused" \
  bash -c "! '$HWM' info '$A/model.glb' --primitive -1 > /dev/null 2>&1 && ! '$HWM' info '$A/colored.ply' --primitive 1 > /dev/null 2>&1"

# A model its exporter split by material: one mesh of two primitives (make_assets.py), and assimp's GLB of the
# two-material OBJ (two meshes): read together, every part marked, the marks read.
for f in split assimp_split; do
  if [[ $f == assimp_split ]]; then command -v assimp > /dev/null || continue; assimp export "$A/model.obj" "$A/assimp_split.glb" -f glb2 > /dev/null 2>&1; fi
  check "assets: $f.glb: both primitives are read together" \
    test "$("$HWM" info "$A/$f.glb" --json | python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["primitives_read"], d["semiregular"])')" = "[0, 1] True"
  "$HWM" embed "$A/$f.glb" "$T/m_$f.glb" "${K[@]}" "${MARKS[@]}" > /dev/null 2>&1
  check "assets: $f.glb: every accessor but the two POSITIONs kept" python3 "$D/gltf_compare.py" "$A/$f.glb" "$T/m_$f.glb" --primitive 0,1 --positions-moved
  check "assets: $f.glb: all three marks read" intact_all "$T/m_$f.glb"
done
"$HWM" normalize "$A/model.glb" "$T/norm.glb" > "$T/norm.txt" 2>&1
check "assets: hwm normalize keeps a GLB's file (every accessor but POSITION) and says the other primitives kept theirs" \
  bash -c "python3 '$D/gltf_compare.py' '$A/model.glb' '$T/norm.glb' --positions-moved > /dev/null && grep -q 'keep their coordinates' '$T/norm.txt'"
# The same for a textured OBJ: vt and vn carried, split at the seams, mtllib and usemtl kept.
"$HWM" remesh "$T/eleph/model.obj" "$T/eleph/r.obj" --base-vertices 300 --levels 3 > "$T/ro.txt" 2>&1
check "assets: remesh of a textured OBJ carries vt and vn, split along the seam, mtllib kept" \
  python3 -c "
def wide(path):
    vt = []; faces = []
    for l in open(path):
        t = l.split()
        if t and t[0] == 'vt': vt.append(float(t[1]))
        elif t and t[0] == 'f': faces.append([int(c.split('/')[1]) - 1 for c in t[1:]])
    return sum(1 for f in faces if max(vt[i] for i in f) - min(vt[i] for i in f) > 0.5)
import sys
text = open('$T/eleph/r.obj').read()
sys.exit(not ('mtllib model.mtl' in text and 'carried onto the remesh: vt and vn' in open('$T/ro.txt').read()
              and wide('$T/eleph/r.obj') <= 3 * wide('$T/eleph/model.obj') + 10))"
# A glTF of points only: described by hwm info (exit 0), refused by embed with a named error.
python3 -c "
import json, struct
doc = {'asset': {'version': '2.0'}, 'buffers': [{'byteLength': 36}], 'bufferViews': [{'buffer': 0, 'byteLength': 36}],
       'accessors': [{'bufferView': 0, 'componentType': 5126, 'count': 3, 'type': 'VEC3', 'min': [0, 0, 0], 'max': [1, 1, 0]}],
       'meshes': [{'primitives': [{'attributes': {'POSITION': 0}, 'mode': 0}]}]}
js = json.dumps(doc).encode(); js += b' ' * ((4 - len(js) % 4) % 4)
blob = struct.pack('<9f', 0, 0, 0, 1, 0, 0, 0, 1, 0)
open('$T/points.glb', 'wb').write(struct.pack('<4sII', b'glTF', 2, 28 + len(js) + len(blob)) + struct.pack('<I4s', len(js), b'JSON') + js +
                                   struct.pack('<I4s', len(blob), b'BIN\0') + blob)"
check "assets: a points-only glTF: info describes it (exit 0), embed refuses it naming the file" \
  bash -c "'$HWM' info '$T/points.glb' | grep -q 'no surface to mark' && { '$HWM' embed '$T/points.glb' '$T/p.glb' --key 7 --robust-text x > /dev/null 2> '$T/perr'; test \$? -ne 0; } && grep -q 'points.glb: the glTF file holds no triangle primitive' '$T/perr'"
