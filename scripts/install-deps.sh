#!/usr/bin/env bash
# Installs the Debian packages litbake needs: `demo` what building and the
# demo need, `all` (the default) also what the tests, benchmarks and fuzzers
# need. Idempotent: packages already present are skipped by apt. Runs as root, or
# through sudo otherwise.
#
#   scripts/install-deps.sh [demo|all]
#   scripts/install-deps.sh check BUILD_DIR
#
# `check` (run by `make test` after configuring) prints the table of optional
# parts that configure wrote to BUILD_DIR/litbake-parts.txt
# (cmake/LitbakeParts.cmake) and exits 1 if a part is off because configure
# did not find its packages although they are installed (below, PART_*),
# as when a package is hidden with CMAKE_DISABLE_FIND_PACKAGE_<name> or
# Python3_EXECUTABLE names another interpreter than Debian's.
set -euo pipefail

# What building litbake and running `make demo` need: the library, the CLI
# and the picture extras.
DEMO_PACKAGES=(
  build-essential cmake pkg-config
  libtinyobjloader-dev     # OBJ + MTL
  libglm-dev               # vector maths
  libeigen3-dev            # sparse solver for the least-squares fit (src/surface/least_squares.cpp)
  libembree-dev            # rays (shadows, AO, render)
  libtbb-dev               # threads
  libjemalloc-dev          # the CLI's allocator (transparent huge pages: docs/speed.md)
  nlohmann-json3-dev       # scene files, --stats
  libcli11-dev             # command line
  libhwy-dev               # SIMD with runtime dispatch
  libpng-dev               # PNG output of render (litbake_extras)
  libtinygltf-dev          # glTF output (.gltf / .glb)
  libdraco-dev             # glTF input: KHR_draco_mesh_compression
  libmeshoptimizer-dev     # glTF input: EXT_meshopt_compression
)
# The optional parts of a test build, by the names of cmake/LitbakeParts.cmake.
PART_python=(python3-dev python3-numpy python3-pybind11 pybind11-dev python3-pytest) # the Python module (python/) and its pytest suite, for Debian's /usr/bin/python3
PART_openmesh=(libopenmesh-dev)   # litbake::openmesh (.om); also the tests' and benchmarks' independent reader
PART_conformance=(libosmesa6-dev) # real OpenGL (Mesa) as test oracle and benchmark peer
PART_assimp=(libassimp-dev)       # viewer check: assimp reads litbake's PLY, OBJ, glTF (tests/viewers)
PART_threejs=(chromium)           # viewer check: three.js's loaders in headless Chromium (tests/viewers/three), with node and npm
PART_blender=(blender)            # viewer check: Blender's importers, blender -b (tests/viewers/blender_check.py); its glTF importer needs python3-numpy too
# What the tests, benchmarks and fuzzers need on top (`make test`, CI).
TEST_PACKAGES=(
  "${PART_python[@]}" "${PART_openmesh[@]}" "${PART_conformance[@]}"
  "${PART_assimp[@]}" "${PART_threejs[@]}" "${PART_blender[@]}"
  libgtest-dev libgmock-dev # tests
  gnuplot-nox              # bench_kernel --variants: run time vs error plot
  assimp-testmodels        # robustness corpus
  clang libclang-rt-14-dev # libFuzzer targets (fuzz/, scripts/fuzz.sh): clang++ -fsanitize=fuzzer
)

installed() {  # installed PACKAGE: is the Debian package installed?
  dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"
}

# Node.js and npm for the three.js check: Debian's, unless a node and npm
# are already on PATH (a nodesource nodejs bundles its own npm, and Debian's
# npm package would conflict with it).
have_node() {
  command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1
}

# part_packages NAME: the packages of part NAME (none for a part without a PART_ list).
part_packages() {
  declare -p "PART_${1//./}" >/dev/null 2>&1 || return 0
  local -n list=PART_${1//./}
  echo "${list[*]}"
}

# part_installed NAME: are part NAME's packages all installed?
part_installed() {
  local p
  for p in $(part_packages "$1"); do
    installed "$p" || return 1
  done
  [ "$1" != three.js ] || have_node
}

# check_parts BUILD_DIR: see the top of this file.
check_parts() {
  local file=$1/litbake-parts.txt name state kind detail status=0
  if [ ! -f "$file" ]; then
    echo "install-deps: error: $file is missing: configure $1 first" >&2
    return 1
  fi
  echo "litbake parts of $1:"
  while IFS=$'\t' read -r name state kind detail; do
    printf '  %-13s %-3s  %s\n' "$name" "$state" "$detail"
  done <"$file"
  while IFS=$'\t' read -r name state kind detail; do
    if [ "$kind" = missing ] && [ -n "$(part_packages "$name")" ] && part_installed "$name"; then
      echo "install-deps: error: $1: the part '$name' is off ($detail) although its packages are" \
           "installed ($(part_packages "$name")); reconfigure $1, or remove it, so that they are found" >&2
      status=1
    fi
  done <"$file"
  return $status
}

if [ "${1:-}" = check ]; then
  check_parts "${2:?usage: scripts/install-deps.sh check BUILD_DIR}"
  exit
fi

case "${1:-all}" in
  demo) PACKAGES=("${DEMO_PACKAGES[@]}") ;;
  all) PACKAGES=("${DEMO_PACKAGES[@]}" "${TEST_PACKAGES[@]}") ;;
  *) echo "usage: scripts/install-deps.sh [demo|all] | check BUILD_DIR" >&2; exit 2 ;;
esac

if [ "${1:-all}" = all ] && ! have_node; then
  PACKAGES+=(nodejs npm)
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PACKAGES[@]}"; do
  installed "$p" || missing+=("$p")
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
