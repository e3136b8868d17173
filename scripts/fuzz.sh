#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, LITBAKE_FUZZ=ON, clang) and runs each
# one for SECONDS, two at a time, from seed corpora made of the shared meshes,
# the example scenes, assimp's test models, litbake's own glTF and .om output,
# OpenMesh's .om output and the kept finds (plus whatever earlier runs added
# to the corpus); a target with a dictionary, fuzz/<target>.dict, gets it.
#
#   scripts/fuzz.sh SECONDS [TARGET...]
#     TARGET: scene obj ply bake off stl mtl gltf gltf_compressed om image cli (default: all)
#
# Environment: FUZZ_BUILD (build folder, default build-fuzz), FUZZ_WORK
# (corpora, logs and crash artifacts, default $FUZZ_BUILD/work), FUZZ_JOBS
# (targets run at once, default 2), FUZZ_BUILD_JOBS (compile jobs, default
# nproc), SHARED_MESHES (default ../shared/meshes), ASSIMP_MODELS (default
# /usr/share/assimp/models), FUZZ_NO_BUILD=1 (run the targets as built).
# Exit status 1 if any target found a crash, leak, timeout or out-of-memory:
# the input is $FUZZ_WORK/artifacts/<target>-crash-*; make it a regression
# test (tests/cli/test_regressions.cpp, file under tests/regressions/).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:?usage: scripts/fuzz.sh SECONDS [TARGET...]}
shift
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=(scene obj ply bake off stl mtl gltf gltf_compressed om image cli)
BUILD=${FUZZ_BUILD:-build-fuzz}
JOBS=${FUZZ_JOBS:-2}
SHARED=${SHARED_MESHES:-../shared/meshes}
ASSIMP=${ASSIMP_MODELS:-/usr/share/assimp/models}

if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLITBAKE_FUZZ=ON \
    -DLITBAKE_BUILD_TESTS=OFF -DLITBAKE_BUILD_BENCH=OFF -DLITBAKE_WITH_OSMESA=OFF >/dev/null
fi
# The glTF and .om seeds are litbake's own output: the program is built too,
# and for .om OpenMesh's example program where OpenMesh is found.
extra=()
[[ " ${TARGETS[*]} " == *" gltf "* || " ${TARGETS[*]} " == *" om "* ]] && extra=(litbake_cli)
if [[ " ${TARGETS[*]} " == *" om "* ]] && cmake --build "$BUILD" --target help | grep litbake_openmesh_bake >/dev/null; then
  extra+=(litbake_openmesh_bake)
fi
[ -n "${FUZZ_NO_BUILD:-}" ] || cmake --build "$BUILD" -j"${FUZZ_BUILD_JOBS:-$(nproc)}" \
  --target $(printf 'fuzz_%s ' "${TARGETS[@]}") "${extra[@]}" >/dev/null
# Absolute paths: fuzz_cli changes directory while it runs a command, and a
# crash artifact must still land here.
BUILD=$(cd "$BUILD" && pwd)
WORK=${FUZZ_WORK:-$BUILD/work}
mkdir -p "$WORK/artifacts" "$WORK/logs"
WORK=$(cd "$WORK" && pwd)
# The small files named *.EXT of the shared meshes and assimp's models (assimp's
# under an assimp- prefix: the names overlap).
copy_small() {  # copy_small EXT DIR
  [ -d "$SHARED" ] && find "$SHARED" -iname "*.$1" -size -64k -exec cp {} "$2/" \; 2>/dev/null || true
  [ -d "$ASSIMP" ] && find "$ASSIMP" -iname "*.$1" -size -64k \
    -exec sh -c 'cp "$1" "$2/assimp-$(basename "$1")"' _ {} "$2" \; 2>/dev/null || true
}
# A tiny STL, ascii and binary (12 facets of a cube; the binary one also with
# a header that starts with "solid", as some exporters write).
tiny_stl() {  # tiny_stl DIR
  local d=$1 f facets=(
    "0 0 0  1 1 0  1 0 0" "0 0 0  0 1 0  1 1 0" "0 0 1  1 0 1  1 1 1" "0 0 1  1 1 1  0 1 1"
    "0 0 0  1 0 0  1 0 1" "0 0 0  1 0 1  0 0 1" "0 1 0  1 1 1  1 1 0" "0 1 0  0 1 1  1 1 1"
    "0 0 0  0 0 1  0 1 1" "0 0 0  0 1 1  0 1 0" "1 0 0  1 1 0  1 1 1" "1 0 0  1 1 1  1 0 1")
  {
    echo "solid cube"
    for f in "${facets[@]}"; do
      set -- $f
      printf ' facet normal 0 0 0\n  outer loop\n   vertex %s %s %s\n   vertex %s %s %s\n   vertex %s %s %s\n  endloop\n endfacet\n' "$@"
    done
    echo "endsolid cube"
  } > "$d/tiny-ascii.stl"
  local header
  for header in "litbake fuzz seed" "solid binary cube"; do
    {
      printf '%-80s' "$header"
      printf '\x0c\x00\x00\x00'
      for f in "${facets[@]}"; do
        printf '\x00\x00\x00\x00%.0s' 1 2 3  # normal
        for c in $f; do  # 0.0f or 1.0f, little endian
          if [ "$c" = 1 ]; then printf '\x00\x00\x80\x3f'; else printf '\x00\x00\x00\x00'; fi
        done
        printf '\x00\x00'
      done
    } > "$d/tiny-binary-${header%% *}.stl"
  done
}
# glTF files from assimp's models that stand alone: as they are when they
# name no other file, else with their buffers and images embedded as data URIs
# (python3), kept when that stays under 64 KiB.
gltf_seeds() {  # gltf_seeds DIR
  [ -d "$ASSIMP" ] || return 0
  find "$ASSIMP" -iname "*.glb" -size -64k -exec sh -c 'cp "$1" "$2/assimp-$(basename "$1")"' _ {} "$1" \; 2>/dev/null || true
  command -v python3 >/dev/null || return 0
  find "$ASSIMP" -iname "*.gltf" -size -64k -print0 | python3 -c '
import base64, json, os, sys, urllib.parse
out = sys.argv[1]
for i, path in enumerate(p for p in sys.stdin.read().split("\0") if p):
    try:
        with open(path, "rb") as f:
            raw = f.read()
        j = json.loads(raw)
        changed = False
        for key in ("buffers", "images"):
            for b in j.get(key, []) if isinstance(j, dict) else []:
                uri = b.get("uri") if isinstance(b, dict) else None
                if not isinstance(uri, str) or uri.startswith("data:"):
                    continue
                with open(os.path.join(os.path.dirname(path), urllib.parse.unquote(uri)), "rb") as f:
                    b["uri"] = "data:application/octet-stream;base64," + base64.b64encode(f.read()).decode()
                changed = True
        data = json.dumps(j).encode() if changed else raw
        if len(data) < 65536:
            with open(os.path.join(out, "assimp-%d-%s" % (i, os.path.basename(path))), "wb") as f:
                f.write(data)
    except Exception:
        pass
' "$1" || true
}
seed() {  # seed TARGET: fills $WORK/seeds/TARGET once
  local t=$1 d="$WORK/seeds/$1"
  [ -d "$d" ] && return 0
  mkdir -p "$d"
  case $t in
    scene) cp scenes/*.json "$d/" ;;
    obj|ply|off) copy_small "$t" "$d" ;;
    image)
      # The small PNG and JPEG textures of the shared meshes and assimp's
      # models, and the kept finds and hand-made files.
      copy_small png "$d"; copy_small jpg "$d"; copy_small jpeg "$d"
      cp tests/regressions/fuzz_image-* "$d/" 2>/dev/null || true ;;
    stl) copy_small stl "$d"; tiny_stl "$d" ;;
    mtl)
      # OBJ, NUL, MTL (fuzz/fuzz_mtl.cpp): each small material library with
      # a quad per material it defines (the first 8).
      local f i=0 name
      for f in $( { [ -d "$SHARED" ] && find "$SHARED" -iname "*.mtl" -size -64k;
                    [ -d "$ASSIMP" ] && find "$ASSIMP" -iname "*.mtl" -size -64k; } 2>/dev/null); do
        {
          printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n'
          grep -a '^[[:space:]]*newmtl' "$f" | head -8 | while read -r _ name; do
            printf 'usemtl %s\nf 1 2 3 4\n' "$name"
          done
          printf 'f 1 3 4\n\0'
          cat "$f"
        } > "$d/seed-$i-$(basename "$f")"
        i=$((i + 1))
      done ;;
    gltf)
      # litbake's own output (bake writes .gltf with an embedded buffer and .glb),
      # from small meshes of each format, colours as bytes and as floats.
      local f i=0 ext colors
      for f in $( { [ -d "$SHARED" ] && find "$SHARED" \( -iname "*.obj" -o -iname "*.ply" -o -iname "*.off" -o -iname "*.stl" \) -size -8k; } 2>/dev/null | head -24); do
        for ext in gltf glb; do
          colors=uchar
          [ $((i % 2)) = 1 ] && colors=float
          "$BUILD/litbake" bake -q --colors "$colors" -o "$d/litbake-$i.$ext" "$f" >/dev/null 2>&1 || true
          i=$((i + 1))
        done
      done
      gltf_seeds "$d"
      # URIs of every kind and morph targets (fuzz/fuzz_gltf.cpp lays out the
      # files they name), kept as regressions and replayed.
      cp tests/regressions/fuzz_gltf-seed-* "$d/" 2>/dev/null || true ;;
    gltf_compressed)
      # The compressed streams of tests/io/compressed/*.glb behind the
      # target's 6-byte header (fuzz/fuzz_gltf_compressed.cpp), and the kept
      # finds (tests/regressions/fuzz_gltf_compressed-*).
      python3 scripts/fuzz_compressed_seeds.py tests/io/compressed "$d" || true
      cp tests/regressions/fuzz_gltf_compressed-* "$d/" 2>/dev/null || true ;;
    om)
      # litbake's .om output (triangles, with and without normals) and
      # OpenMesh's (polygons, vertex or face colours) of small meshes, and the
      # kept finds and hand-made files (tests/regressions/fuzz_om-*).
      local f i=0 flat
      for f in $( { [ -d "$SHARED" ] && find "$SHARED" \( -iname "*.obj" -o -iname "*.ply" -o -iname "*.off" \) -size -8k; } 2>/dev/null | head -24); do
        if [ $((i % 2)) = 1 ]; then
          "$BUILD/litbake" bake -q --write-normals -o "$d/litbake-$i.om" "$f" >/dev/null 2>&1 || true
        else
          "$BUILD/litbake" bake -q -o "$d/litbake-$i.om" "$f" >/dev/null 2>&1 || true
        fi
        if [ -x "$BUILD/litbake_openmesh_bake" ]; then
          flat=()
          [ $((i % 2)) = 1 ] && flat=(--flat)
          "$BUILD/litbake_openmesh_bake" "$f" "$d/openmesh-$i.om" "${flat[@]}" >/dev/null 2>&1 || true
        fi
        i=$((i + 1))
      done
      cp tests/regressions/fuzz_om-* "$d/" 2>/dev/null || true ;;
    cli)
      # Arguments, NUL-separated (fuzz/fuzz_cli.cpp); the files are mesh.obj,
      # mesh.mtl and scene.json in the command's own directory.
      local a i=0
      while IFS= read -r a; do
        printf '%s' "$a" | tr '|' '\0' > "$d/seed-$i"
        i=$((i + 1))
      done <<'SEEDS'
--help
--version
bake|--help
bake|mesh.obj|-o|out.ply
bake|mesh.obj|-o|out.obj|--scene|scene.json|--shading|flat|--write-normals
bake|mesh.obj|-o|out.gltf|--colors|float|--hdr|--shading|crease|--crease-angle|45
bake|mesh.obj|-o|out.glb|--normals|area|--materials|scene|--kernel|double|-q
bake|mesh.obj|-o|out.ply|--ascii|--shadows|--shadow-samples|4|--scene|scene.json|--threads|2
bake|mesh.obj|-o|out.ply|--ao|8|--ao-distance|inf|--write-ao|--stats|stats.json
bake|mesh.obj|-o|mesh.obj|--force|--kernel|fast
bake|mesh.obj|-o|out.ply|--write-ao
bake|mesh.obj|-o|out.ply|--hdr
bake|nothere.obj|-o|out.ply
info|mesh.obj
info|--json|mesh.obj
info|scene.json
render|mesh.obj|-o|out.png
render|mesh.obj|-o|out.png|--size|8x6|--samples|2|--projection|ortho|--background|0,0,0,0.5
render|mesh.obj|-o|out.png|--camera|3,3,3,0,0,0,0,1,0|--scene|scene.json|--projection|perspective
render|mesh.obj|-o|out.png|--size|0x0
compare|mesh.obj|-o|report|--size|8x6
compare|gen:icosphere:1|-o|report|--diff-gain|4|--analytic
compare|gen:uvsphere:6x8|-o|report|--scene|scene.json|--crease-angle|60
compare|gen:torus:6x4|-o|report|--camera|0,0,5,0,0,0,0,1,0|--samples|1
SEEDS
      ;;
    bake)
      # mode byte, scene JSON, NUL, mesh (fuzz/fuzz_bake.cpp); small meshes of each format.
      local i=0 f s mode
      for f in $( { [ -d "$SHARED" ] && find "$SHARED" \( -iname "*.obj" -o -iname "*.ply" -o -iname "*.off" -o -iname "*.stl" \) -size -16k; } 2>/dev/null); do
        case "${f,,}" in *.obj) mode=0 ;; *.ply) mode=1 ;; *.off) mode=2 ;; *.stl) mode=3 ;; esac
        for s in scenes/*.json; do
          { printf "\\x$(printf %02x $(( mode | (i % 8) << 2 )))"; cat "$s"; printf '\0'; cat "$f"; } > "$d/seed-$i"
          i=$((i + 1))
        done
      done ;;
  esac
}
run_one() {
  local t=$1 corpus="$WORK/corpus/$1"
  mkdir -p "$corpus"
  seed "$t"
  local maxlen=65536
  [ "$t" = scene ] && maxlen=8192
  [ "$t" = cli ] && maxlen=4096
  local dict=()
  [ -f "fuzz/$t.dict" ] && dict=(-dict="$PWD/fuzz/$t.dict")
  "$BUILD/fuzz/fuzz_$t" "$corpus" "$WORK/seeds/$t" "${dict[@]}" -max_total_time="$SECONDS_PER_TARGET" -max_len=$maxlen \
    -timeout=20 -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$WORK/artifacts/$t-" \
    </dev/null >"$WORK/logs/$t.log" 2>&1
}
status=0
pids=()
names=()
for t in "${TARGETS[@]}"; do
  run_one "$t" & pids+=($!); names+=("$t")
  if [ ${#pids[@]} -ge "$JOBS" ]; then
    wait "${pids[0]}" || { echo "fuzz.sh: fuzz_${names[0]} FAILED (log: $WORK/logs/${names[0]}.log)"; status=1; }
    pids=("${pids[@]:1}"); names=("${names[@]:1}")
  fi
done
for k in "${!pids[@]}"; do
  wait "${pids[$k]}" || { echo "fuzz.sh: fuzz_${names[$k]} FAILED (log: $WORK/logs/${names[$k]}.log)"; status=1; }
done
for t in "${TARGETS[@]}"; do
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$WORK/logs/$t.log" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'cov: [0-9]*' "$WORK/logs/$t.log" | tail -1 || true)
  echo "fuzz.sh: fuzz_$t: ${runs} executions in ${SECONDS_PER_TARGET} s, ${cov:-cov: ?}, corpus $(ls "$WORK/corpus/$t" | wc -l) inputs"
done
ls "$WORK/artifacts" | grep -q . && { echo "fuzz.sh: artifacts:"; ls -l "$WORK/artifacts"; status=1; }
exit $status
