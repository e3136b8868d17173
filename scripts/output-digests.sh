#!/usr/bin/env bash
# Digests of a fixed set of outputs, to check that a change of code that
# should not change results leaves every byte as it was:
#
#   scripts/output-digests.sh BUILD_DIR > before.txt   (on the old tree)
#   scripts/output-digests.sh BUILD_DIR > after.txt    (on the new tree)
#   diff before.txt after.txt
#
# Each line is "<sha256>  <name>"; a command that fails gives "FAILED  <name>".
# The set covers every output format, each shading and normal weighting,
# shadows (point and area lights), AO in both modes with the AO attribute and
# alpha, the least-squares fit, the error measurement, refinement, .om in
# and out, two-sided lighting with and without a viewer, MTL materials, the
# light rig, generated and glTF inputs, glTF assets written back and an OBJ's
# materials in a GLB, and the outputs of info, render and
# compare that hold no timings. Meshes from ../shared/meshes are used where
# that folder exists (lines for them are left out otherwise, with a note on
# stderr).
set -uo pipefail
build=${1:?usage: scripts/output-digests.sh BUILD_DIR}
root=$(cd "$(dirname "$0")/.." && pwd)
cli=$(cd "$build" && pwd)/litbake
shared=$root/../shared/meshes
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cd "$root"

# bake NAME OUTPUT-EXT ARGS...: one bake, its output's digest as NAME.
bake() {
  local name=$1 ext=$2
  shift 2
  if "$cli" bake "$@" -o "$out/$name.$ext" -q --no-progress --threads 2 >/dev/null 2>&1; then
    echo "$(sha256sum <"$out/$name.$ext" | cut -d' ' -f1)  $name.$ext"
  else
    echo "FAILED  $name.$ext"
  fi
}

torus=meshes/torus.ply
bake torus-default ply $torus
bake torus-ascii ply $torus --ascii --write-normals
bake torus-float ply $torus --colors float --hdr --scene scenes/shiny.json
bake torus-obj obj $torus --scene scenes/shiny.json
bake torus-gltf gltf $torus --scene scenes/shiny.json --write-normals
bake torus-glb glb $torus --scene scenes/spotlights.json
bake torus-glb-float glb $torus --colors float
bake torus-om om $torus --scene scenes/shiny.json
bake torus-om-normals om $torus --write-normals
bake torus-flat ply $torus --shading flat --scene scenes/shiny.json
bake torus-crease ply $torus --shading crease --crease-angle 20
for w in uniform area angle max; do bake "uvsphere-$w" ply meshes/uvsphere.ply --normals "$w" --scene scenes/shiny.json; done
bake uvsphere-file ply meshes/uvsphere.ply --normals file
bake icosphere-spot ply meshes/icosphere.ply --scene scenes/spotlights.json --kernel double
bake icosphere-fast ply meshes/icosphere.ply --scene scenes/spotlights.json --kernel fast
bake icosphere-scalar ply meshes/icosphere.ply --scene scenes/spotlights.json --kernel scalar
bake sphere-shadows ply meshes/sphere-over-plane.obj --shadows --scene scenes/shadow-showcase.json
bake sphere-ao ply meshes/sphere-over-plane.obj --ao 16 --write-ao
bake sphere-ao-full glb meshes/sphere-over-plane.obj --ao 16 --ao-mode full --ao-to-alpha --write-ao
bake sphere-ao-dist ply meshes/sphere-over-plane.obj --ao 8 --ao-distance 0.5 --shadows
bake ngons-mtl obj meshes/ngons.obj
bake ngons-scene-mat ply meshes/ngons.obj --materials scene
bake cube-two-sided ply meshes/cube.obj --scene scenes/two-sided.json
bake plane-two-sided-view glb meshes/plane.ply --scene scenes/two-sided.json --camera 0,1,3,0,0,0,0,1,0
bake torus-rig ply $torus --lights auto
bake torus-rig-up glb $torus --lights auto --up z --camera 3,2,1,0,0,0,0,0,1
bake torus-measure ply $torus --measure-error
bake torus-lsq ply $torus --fit least-squares --scene scenes/shiny.json
bake torus-lsq-smooth ply $torus --fit least-squares --fit-smoothing 0.5 --scene scenes/shiny.json
bake torus-refine ply $torus --max-error 2 --scene scenes/shiny.json --error-density 2
bake uvsphere-refine-budget obj meshes/uvsphere.ply --max-error 0.5 --max-vertices 1500 --scene scenes/shiny.json
bake gen-uvsphere ply gen:uvsphere:8x16 --scene scenes/shiny.json
bake gen-icosphere glb gen:icosphere:2
bake gen-torus obj gen:torus:12x8 --shading flat
# A glTF input (litbake's own output read back) and an .om input.
"$cli" bake $torus -o "$out/in.glb" -q --write-normals >/dev/null 2>&1
"$cli" bake $torus -o "$out/in.om" -q --write-normals >/dev/null 2>&1
bake from-glb ply "$out/in.glb" --scene scenes/shiny.json
bake from-om ply "$out/in.om" --scene scenes/shiny.json
bake from-om-flat om "$out/in.om" --shading flat --ao 4

if [ -d "$shared" ]; then
  spot=$shared/common3d/spot/spot_triangulated.obj
  cornell=$shared/mcguire/cornellbox/CornellBox-Original.obj
  bake spot-rig ply "$spot" --lights auto
  bake spot-rig-ao glb "$spot" --lights auto --ao 8 --ao-mode full
  bake fandisk-crease ply "$shared/common3d/fandisk.obj" --shading crease --scene scenes/fandisk.json
  bake cornell-area ply "$cornell" --scene scenes/cornellbox-area.json --shadows --shadow-samples 8
  bake cornell-refine ply "$cornell" --scene scenes/cornellbox-area.json --max-error 4 --error-density 1
  bake cornell-lsq obj "$cornell" --scene scenes/cornellbox-area.json --fit least-squares --error-density 2
  bake bunny-two-sided glb "$shared/common3d/stanford-bunny.obj" --scene scenes/two-sided.json
else
  echo "output-digests: $shared not found: the shared-mesh bakes are left out" >&2
fi

# glTF assets written back, and an OBJ's materials and textures in a GLB
# (Debian's assimp-testmodels).
models=/usr/share/assimp/models
if [ -d "$models" ]; then
  bake box-asset glb "$models/glTF2/BoxTextured-glTF/BoxTextured.gltf" --scene scenes/shiny.json
  bake engine-asset-flat gltf "$models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb" --shading flat
  bake spider-materials glb "$models/OBJ/spider.obj" --scene scenes/shiny.json
else
  echo "output-digests: $models not found: the asset bakes are left out" >&2
fi

# info --json, render and compare (its report.json and pictures; report.md holds timings).
if "$cli" info "$torus" --json >"$out/info.json" 2>/dev/null; then
  echo "$(sha256sum <"$out/info.json" | cut -d' ' -f1)  info-torus.json"
else
  echo "FAILED  info-torus.json"
fi
if "$cli" info meshes/ngons.obj --json >"$out/info2.json" 2>/dev/null; then
  echo "$(sha256sum <"$out/info2.json" | cut -d' ' -f1)  info-ngons.json"
else
  echo "FAILED  info-ngons.json"
fi
if "$cli" render "$out/torus-default.ply" -o "$out/torus.png" --size 160x120 --scene scenes/shiny.json \
     --threads 2 --no-progress >/dev/null 2>&1; then
  echo "$(sha256sum <"$out/torus.png" | cut -d' ' -f1)  render-torus.png"
else
  echo "FAILED  render-torus.png"
fi
if "$cli" compare meshes/uvsphere.ply -o "$out/cmp" --size 96x72 --scene scenes/shiny.json --threads 2 \
     --no-progress >/dev/null 2>&1; then
  for f in $(cd "$out/cmp" && ls | grep -v '\.md$' | sort); do
    if [ "$f" = report.json ]; then
      # report.json holds the variants' timings: digest it without the "seconds" values.
      sed -E 's/"(seconds|[a-z_]*_s)": *[0-9.eE+-]+/"\1": 0/g' "$out/cmp/$f" | sha256sum | cut -d' ' -f1 |
        sed "s|\$|  compare/$f|"
    else
      echo "$(sha256sum <"$out/cmp/$f" | cut -d' ' -f1)  compare/$f"
    fi
  done
else
  echo "FAILED  compare"
fi
