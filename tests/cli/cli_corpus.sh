# Files other tools wrote (sourced by run_cli_tests.sh): issue 26. Every mesh file of Debian's
# assimp-testmodels (47 OBJ, OFF, PLY and STL files from many exporters, with assimp's own invalid files):
# `hwm info` describes each file it can parse and exits 0, names the file and the reason on the rest, and
# nothing but hwm's own lines reaches the terminal; `hwm embed` refuses or embeds with a clear message.
CORPUS=/usr/share/assimp/models
if [[ ! -d $CORPUS ]]; then
  bad "the assimp-testmodels corpus is missing ($CORPUS): install the packages of scripts/packages.txt"
else
  # The files hwm cannot parse, and why (docs/corpus.md): every other file must be described.
  declare -A refused=(
    [OBJ/number_formats.obj]="'3.1+e2' is not a number"
    [OFF/invalid.off]="fewer indices than its count"
    [PLY/issue623.ply]="too few values for element vertex"
    [PLY/pond.0.ply]="truncated or forged header"
    [invalid/OutOfMemory.off]="more than hwm can index"
    [invalid/empty.obj]="empty file"
    [invalid/empty.off]="empty file"
    [invalid/empty.ply]="empty file"
    [invalid/malformed.obj]="out of range"
  )
  described=0 refusals=0 info_bad=() embed_bad=() embedded=0
  while IFS= read -r f; do
    rel=${f#$CORPUS/}
    "$HWM" info "$f" > "$T/ci.out" 2> "$T/ci.err"; rc=$?
    if [[ -n ${refused[$rel]:-} ]]; then
      # One line on stderr: hwm's, naming the file and the reason; nothing on stdout.
      if [[ $rc -eq 1 && ! -s $T/ci.out && $(wc -l < "$T/ci.err") -eq 1 ]] &&
         grep -qF "hwm info: error: $f: " "$T/ci.err" && grep -qF "${refused[$rel]}" "$T/ci.err"; then
        refusals=$((refusals + 1))
      else
        info_bad+=("$rel (rc $rc: $(head -c 300 "$T/ci.err"))")
      fi
    else
      # Exit 0, stderr silent, stdout: the file's line, then hwm's indented lines only.
      if [[ $rc -eq 0 && ! -s $T/ci.err ]] && [[ "$(head -1 "$T/ci.out")" == "$f ("* ]] &&
         ! tail -n +2 "$T/ci.out" | grep -qv '^  ' &&
         "$HWM" info "$f" --json > "$T/ci.json" 2> "$T/ci.err" && [[ ! -s $T/ci.err ]] &&
         python3 -c "
import json; d = json.load(open('$T/ci.json'))
for k in ('format', 'vertices', 'faces', 'face_sides', 'components', 'boundary_loops', 'isolated_vertices',
          'non_manifold_edges', 'non_manifold_vertices', 'usable', 'semiregular', 'problems', 'suggestions'):
    assert k in d, k
assert d['usable'] == (not d['problems'] and d['polygons'] == 0 and d['short_faces'] == 0), d
assert d['suggestions'], 'no advice'"; then
        described=$((described + 1))
      else
        info_bad+=("$rel (rc $rc: $(head -c 300 "$T/ci.err"))")
      fi
    fi
    "$HWM" embed "$f" "$T/ce.ply" --key corpus --robust-text c > "$T/ce.out" 2> "$T/ce.err"; rc=$?
    rm -f "$T/ce.ply.tmp"*
    if [[ $rc -eq 0 && -s $T/ce.ply ]]; then
      embedded=$((embedded + 1))
    elif [[ $rc -eq 1 ]] && head -1 "$T/ce.err" | grep -qF "hwm embed: error: $f: " && ! grep -qv '^hwm embed: ' "$T/ce.err"; then
      :
    else
      embed_bad+=("$rel (rc $rc: $(head -c 300 "$T/ce.err"))")
    fi
    rm -f "$T/ce.ply"
  done < <(find "$CORPUS" -type f \( -iname '*.obj' -o -iname '*.off' -o -iname '*.ply' -o -iname '*.stl' \) | sort)
  check "corpus: hwm info describes 38 files and refuses the 9 it cannot parse, naming them (${info_bad[*]:-})" \
    test "${#info_bad[@]}" -eq 0 -a "$described" -eq 38 -a "$refusals" -eq 9
  check "corpus: hwm embed refuses every file with hwm's own message only (${embed_bad[*]:-})" \
    test "${#embed_bad[@]}" -eq 0 -a "$embedded" -eq 0
  # The four STL files OpenMesh used to print for: the problem is in hwm's description instead.
  "$HWM" info "$CORPUS/STL/Spider_binary.stl" > "$T/sp.out" 2>&1
  check "corpus: Spider_binary.stl names its inconsistent edges, merges 1368 facets, drops 56 collapsed ones" \
    grep -q "edges between inconsistently oriented faces" "$T/sp.out"
  check "corpus: Spider_binary.stl facet counts" grep -q "STL facets 1368, corners merged by exact position, 56 facets" "$T/sp.out"
  "$HWM" info "$CORPUS/OBJ/box.obj" --json > "$T/box.json"
  check "corpus: box.obj is 6 quads, usable with --triangulate" \
    python3 -c "import json; d=json.load(open('$T/box.json')); assert d['face_sides'] == {'4': 6} and d['usable_with_triangulate'] and not d['usable'], d"
  "$HWM" info "$CORPUS/OBJ/box_UTF16BE.obj" --json > "$T/box16.json"
  check "corpus: the UTF-16 box reads as the box" \
    python3 -c "import json; a=json.load(open('$T/box.json')); b=json.load(open('$T/box16.json')); assert b['utf16'] and (a['vertices'], a['faces']) == (b['vertices'], b['faces'])"
  "$HWM" info "$CORPUS/PLY/points.ply" --json > "$T/pts.json"
  check "corpus: a point cloud is described as one" \
    python3 -c "import json; d=json.load(open('$T/pts.json')); assert d['faces'] == 0 and d['vertices'] > 0 and 'no faces' in d['problems'][0]"
  # A refused embed of a valid but not semiregular mesh points to hwm remesh.
  "$HWM" embed "$CORPUS/PLY/cube_binary.ply" "$T/c.ply" --key k --robust-text c 2> "$T/cube.err"
  check "corpus: a non-semiregular input's refusal points to hwm remesh" grep -q "hint: \`hwm remesh" "$T/cube.err"
fi
