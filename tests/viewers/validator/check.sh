#!/bin/sh
# ctest gltf.validator: bakes glTF inputs and litbake's own meshes to glTF
# with the options that change what the glTF writer writes, and some of its
# outputs again, then runs the Khronos glTF-Validator (npm gltf-validator,
# pinned by package-lock.json)
# over every file written. SKIP (77) without node or npm.
#   check.sh SOURCE_DIR WORK_DIR LITBAKE_CLI PROJECT_DIR
set -eu
src=$1 work=$2 cli=$3 project=$4
for p in node npm; do
  command -v "$p" >/dev/null 2>&1 || { echo "SKIP: $p is not installed"; exit 77; }
done
mkdir -p "$work"
cp "$src/package.json" "$src/package-lock.json" "$src/validate.mjs" "$work/"
cd "$work"
if ! cmp -s package-lock.json node_modules/.litbake-lock 2>/dev/null; then
  npm ci --no-audit --no-fund --loglevel=error
  cp package-lock.json node_modules/.litbake-lock
fi
out="$work/files"
rm -rf "$out"
mkdir -p "$out"
models=/usr/share/assimp/models/glTF2
bake() {  # bake NAME INPUT EXT [OPTIONS...]
  name=$1 input=$2 ext=$3
  shift 3
  "$cli" bake "$input" -o "$out/$name.$ext" -q "$@"
}
torus="$project/meshes/torus.ply"
bake torus-glb "$torus" glb
bake torus-gltf-float "$torus" gltf --colors float --write-normals
bake torus-two-sided "$torus" glb --scene "$project/scenes/two-sided.json"
bake torus-ao "$torus" glb --ao 4 --write-ao --ao-to-alpha
if [ -d "$models" ]; then
  for form in BoxTextured-glTF-Binary/BoxTextured.glb BoxTextured-glTF/BoxTextured.gltf \
              BoxTextured-glTF-Embedded/BoxTextured.gltf; do
    tag=$(dirname "$form")
    for ext in glb gltf; do
      bake "$tag-keep" "$models/$form" "$ext"
      bake "$tag-ignore" "$models/$form" "$ext" --texture ignore
      bake "$tag-bake" "$models/$form" "$ext" --texture bake
    done
  done
  bake box-two-sided "$models/BoxTextured-glTF-Binary/BoxTextured.glb" glb --scene "$project/scenes/two-sided.json"
  bake box-flat "$models/BoxTextured-glTF/BoxTextured.gltf" gltf --shading flat --write-normals --colors float
  bake engine "$models/2CylinderEngine-glTF-Binary/2CylinderEngine.glb" glb
  bake engine-flat "$models/2CylinderEngine-glTF-Binary/2CylinderEngine.glb" gltf --shading flat
  bake skin "$models/simple_skin/simple_skin.gltf" gltf
  bake skin-glb "$models/simple_skin/simple_skin.gltf" glb --write-normals
  bake morph "$models/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf" glb
  bake morph-flat "$models/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf" gltf --shading flat
  bake transform "$models/textureTransform/TextureTransformTest.gltf" gltf
  # Refined: the asset kept, each midpoint's attributes made from its edge's ends.
  bake box-refined "$models/BoxTextured-glTF/BoxTextured.gltf" glb --max-error 0.05 --max-vertices 400 \
    --scene "$project/scenes/shiny.json"
  # (a refinement of many meshes, some placed by several nodes)
  bake engine-refined "$models/2CylinderEngine-glTF-Binary/2CylinderEngine.glb" glb --max-error 0.5 \
    --max-vertices 100000 --scene "$project/scenes/shiny.json"
fi
# Baked files baked again: what the first bake wrote in place of the input's
# COLOR_0 and indices is replaced in turn, and nothing is left behind.
bake torus-glb-again "$out/torus-glb.glb" glb
if [ -d "$models" ]; then
  bake engine-again "$out/engine.glb" glb
  bake engine-flat-again "$out/engine-flat.gltf" gltf --shading flat
fi
# An OBJ's texture coordinates as TEXCOORD_0, and those of its refinement
# (interpolated at the new vertices), with its materials' textures.
spider=/usr/share/assimp/models/OBJ/spider.obj
if [ -f "$spider" ]; then
  bake spider-uv "$spider" glb
  bake spider-uv "$spider" gltf
  bake spider-refined "$spider" glb --max-error 3 --max-vertices 4000
fi
# Compressed copies (tests/io/compressed/README.md): written decoded.
for f in "$project"/tests/io/compressed/*.glb; do
  name=$(basename "$f" .glb)
  bake "compressed-$name" "$f" glb
  bake "compressed-$name" "$f" gltf
done
exec node validate.mjs "$out"
