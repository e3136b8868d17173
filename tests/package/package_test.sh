#!/bin/sh
# tests/package/package_test.sh: the CMake package, used the way a consumer
# uses it (docs/library.md). ctest runs it as two tests:
#   package_consumer (MODE consumer):
#   1. installs the main build (static libraries) into a temporary prefix,
#      builds examples/downstream against it (find_package(litbake CONFIG)),
#      with the packages no installed target needs (CLI11, GoogleTest,
#      pybind11, Python 3, pkg-config) hidden from find_package, runs it, and
#      compares its PLY with the CLI's for the same mesh and
#      examples/downstream/scene.json: the bytes must be identical;
#   2. configures and builds a shared build of just the libraries
#      (-DBUILD_SHARED_LIBS=ON, no tests, benchmarks or CLI) in this test's
#      folder, installs it, checks which symbols liblitbake.so exports (and
#      that every public header exports its declarations), and
#      builds the same downstream project against it with every private
#      dependency hidden from find_package (CMAKE_DISABLE_FIND_PACKAGE_*): a
#      shared litbake's consumers need only glm. Its output must be the same
#      bytes too.
#   package_core_only (MODE core):
#   3. configures the same shared build folder for the core alone
#      (-DLITBAKE_BUILD_CLI=OFF -DLITBAKE_BUILD_EXTRAS=OFF, no tests or
#      benchmarks) with CLI11, OpenMesh, pybind11, Python 3, GoogleTest
#      and pkg-config (so jemalloc and OSMesa) hidden from find_package (a
#      REQUIRED search for a hidden package fails configure, an optional one
#      finds nothing), builds and installs the target litbake alone, checks
#      that nothing of litbake::extras or litbake::openmesh is installed and
#      that find_package(litbake COMPONENTS extras) fails, and builds the
#      downstream project against it with those packages and every private
#      dependency hidden. Its output must be the CLI's bytes.
# The shared build folder is kept between runs and between the two tests
# (ctest runs them one at a time: RESOURCE_LOCK): the core's objects, built
# with the same flags in both configurations, are compiled once, and with
# ccache, if the main build uses it, a rerun recompiles nothing. The
# prefixes and downstream builds are made afresh. Exit 77 (ctest: skipped)
# only if cmake is missing.
#
# Usage: package_test.sh MODE SOURCE_DIR MAIN_BUILD_DIR WORK_DIR CLI CMAKE
#                        BUILD_TYPE GENERATOR C_COMPILER CXX_COMPILER LAUNCHER MESH
#   MODE: consumer or core
set -eu

MODE=$1
shift
SRC=$1 MAIN=$2 WORK=$3 CLI=$4 CMAKE=$5 BUILD_TYPE=$6 GENERATOR=$7 CC_=$8 CXX_=$9
shift 9
LAUNCHER=$1 MESH=$2
case $MODE in consumer | core) ;; *) echo "package test: FAIL: MODE is '$MODE', not consumer or core"; exit 1 ;; esac

if ! command -v "$CMAKE" >/dev/null 2>&1; then
  echo "package test: SKIP: cmake ($CMAKE) is not available"
  exit 77
fi

fail() {
  echo "package test: FAIL: $*"
  exit 1
}

# Runs a command with its output in a log file, shown only if it fails.
logged() {
  log=$1
  shift
  if ! "$@" >"$log" 2>&1; then
    tail -n 60 "$log"
    fail "$* (log: $log)"
  fi
}

# configure ARGS...: cmake with the generator, build type, compilers and
# ccache launcher of the main build, for every build here.
configure() {
  "$CMAKE" -G "$GENERATOR" -DCMAKE_BUILD_TYPE="$BUILD_TYPE" -DCMAKE_C_COMPILER="$CC_" -DCMAKE_CXX_COMPILER="$CXX_" \
    ${LAUNCHER:+"-DCMAKE_C_COMPILER_LAUNCHER=$LAUNCHER"} ${LAUNCHER:+"-DCMAKE_CXX_COMPILER_LAUNCHER=$LAUNCHER"} "$@"
}

SCENE=$SRC/examples/downstream/scene.json
SHARED=$WORK/shared-build
OUT=$WORK/out-$MODE
# The packages hidden from find_package, by what needs them:
#   PRIVATE_PACKAGES    the core's and litbake::extras' private dependencies,
#                       which a shared litbake's consumer does not need;
#   BUILD_ONLY_PACKAGES what only litbake's own targets need (the program,
#                       the tests, the Python module, the oracle, jemalloc
#                       through pkg-config): never an installed library;
#   PART_PACKAGES       what litbake::extras and litbake::openmesh add.
PRIVATE_PACKAGES="tinyobjloader nlohmann_json TBB embree hwy TinyGLTF PNG JPEG"
BUILD_ONLY_PACKAGES="CLI11 GTest pybind11 Python3 PkgConfig"
PART_PACKAGES="OpenMesh"

# hidden VALUE PACKAGE...: -DCMAKE_DISABLE_FIND_PACKAGE_<PACKAGE>=VALUE for each.
hidden() {
  value=$1
  shift
  for p in "$@"; do
    printf ' -DCMAKE_DISABLE_FIND_PACKAGE_%s=%s' "$p" "$value"
  done
}

# config_dir PREFIX: the folder of the litbakeConfig.cmake installed in PREFIX.
config_dir() {
  if [ -f "$1/lib/cmake/litbake/litbakeConfig.cmake" ]; then
    echo "$1/lib/cmake/litbake"
  else
    dirname "$(find "$1" -name litbakeConfig.cmake | head -n 1)"
  fi
}

# downstream NAME PREFIX "PACKAGE...": builds examples/downstream against
# PREFIX in $WORK/NAME-downstream with the PACKAGEs hidden from find_package
# (a REQUIRED search for one fails), runs it and compares its PLY with the CLI's.
downstream() {
  name=$1 prefix=$2 packages=$3
  # shellcheck disable=SC2046,SC2086
  logged "$WORK/$name-downstream.log" configure -S "$SRC/examples/downstream" -B "$WORK/$name-downstream" \
    -DCMAKE_PREFIX_PATH="$prefix" $(hidden ON $packages)
  logged "$WORK/$name-downstream-build.log" "$CMAKE" --build "$WORK/$name-downstream" --verbose
  logged "$OUT/$name-run.log" "$WORK/$name-downstream/downstream" "$MESH" "$OUT/$name.ply"
  cmp "$OUT/cli.ply" "$OUT/$name.ply" || fail "the $name consumer's PLY differs from the CLI's"
}

# configure_libraries EXTRAS HIDE: configures $SHARED, the shared build of the
# libraries, with LITBAKE_BUILD_EXTRAS=EXTRAS and the build-only and part
# packages hidden (HIDE=ON) or not (OFF). Each call sets every one of these,
# so that it undoes what the other configuration set in the cache.
configure_libraries() {
  # shellcheck disable=SC2046,SC2086
  configure -S "$SRC" -B "$SHARED" -DBUILD_SHARED_LIBS=ON -DLITBAKE_BUILD_TESTS=OFF \
    -DLITBAKE_BUILD_BENCH=OFF -DLITBAKE_BUILD_CLI=OFF -DLITBAKE_WITH_OSMESA=OFF -DLITBAKE_BUILD_EXTRAS="$1" \
    $(hidden "$2" $BUILD_ONLY_PACKAGES $PART_PACKAGES)
}

# build_libraries NAME EXTRAS HIDE [TARGET...]: configures $SHARED (afresh
# once more if a folder left by an interrupted or older run fails to
# configure), builds the TARGETs (default: every library it has) and
# installs them into $WORK/NAME-prefix.
build_libraries() {
  name=$1 extras=$2 hide=$3
  shift 3
  targets=$*
  echo "package test: configuring $SHARED ($name)"
  if ! configure_libraries "$extras" "$hide" >"$WORK/$name-configure.log" 2>&1; then
    rm -rf "$SHARED"
    logged "$WORK/$name-configure.log" configure_libraries "$extras" "$hide"
  fi
  if [ -z "$targets" ]; then
    targets="litbake litbake_extras"
    if "$CMAKE" --build "$SHARED" --target help 2>/dev/null | grep -q litbake_openmesh; then
      targets="$targets litbake_openmesh"  # installed with the others where OpenMesh is found
    fi
  fi
  echo "package test: building $targets ($name)"
  # shellcheck disable=SC2086
  logged "$WORK/$name-build.log" "$CMAKE" --build "$SHARED" -j2 --target $targets
  logged "$WORK/$name-install.log" "$CMAKE" --install "$SHARED" --prefix "$WORK/$name-prefix"
}

# --- 1. static ---------------------------------------------------------------
static_consumer() {
  echo "package test: installing the main build into $WORK/static-prefix"
  logged "$WORK/static-install.log" "$CMAKE" --install "$MAIN" --prefix "$WORK/static-prefix"
  CONFIG_DIR=$(config_dir "$WORK/static-prefix")
  for f in litbakeConfig.cmake litbakeConfigVersion.cmake litbakeTargets.cmake; do
    [ -f "$CONFIG_DIR/$f" ] || fail "$f is not installed"
  done
  grep -q '^#define LITBAKE_VERSION_MAJOR [0-9]' "$WORK/static-prefix/include/litbake/version.h" ||
    fail "version.h lacks LITBAKE_VERSION_MAJOR"
  # Every public header with declarations exports them from a shared litbake.
  for h in "$WORK/static-prefix/include/litbake/"*.h; do
    case ${h##*/} in litbake.h | version.h) continue ;; esac
    grep -q '^#pragma GCC visibility push(default)' "$h" && grep -q '^#pragma GCC visibility pop' "$h" ||
      fail "${h##*/} does not export its declarations (#pragma GCC visibility push(default) ... pop; docs/library.md)"
  done

  # litbakeConfigVersion.cmake: the same major version, not older, matches.
  VERSION=$(sed -n 's/^#define LITBAKE_VERSION_STRING "\(.*\)"/\1/p' "$WORK/static-prefix/include/litbake/version.h")
  MAJOR=${VERSION%%.*}
  cat >"$WORK/version-check.cmake" <<EOF
foreach(want IN ITEMS "$VERSION" "$MAJOR.0" "$((MAJOR + 1)).0" "$MAJOR.99")
  set(PACKAGE_FIND_VERSION \${want})
  string(REPLACE "." ";" parts \${want})
  list(GET parts 0 PACKAGE_FIND_VERSION_MAJOR)
  list(GET parts 1 PACKAGE_FIND_VERSION_MINOR)
  unset(PACKAGE_VERSION_COMPATIBLE)
  include("$CONFIG_DIR/litbakeConfigVersion.cmake")
  message("\${want} \${PACKAGE_VERSION_COMPATIBLE}")
endforeach()
EOF
  "$CMAKE" -P "$WORK/version-check.cmake" >"$OUT/version-check.txt" 2>&1
  printf '%s\n' "$VERSION TRUE" "$MAJOR.0 TRUE" "$((MAJOR + 1)).0 FALSE" "$MAJOR.99 FALSE" >"$OUT/version-expected.txt"
  cmp -s "$OUT/version-check.txt" "$OUT/version-expected.txt" ||
    fail "litbakeConfigVersion.cmake answers $(tr '\n' ' ' <"$OUT/version-check.txt")"

  echo "package test: building examples/downstream against the static install, build-only packages hidden"
  downstream static "$WORK/static-prefix" "$BUILD_ONLY_PACKAGES"
  echo "package test: static consumer: same bytes as the CLI ($(wc -c <"$OUT/cli.ply") bytes)"
}

# --- 2. shared ---------------------------------------------------------------
shared_consumer() {
  build_libraries shared ON OFF
  LIB=$(find "$WORK/shared-prefix" -name 'liblitbake.so' | head -n 1)
  [ -n "$LIB" ] || fail "liblitbake.so is not installed"
  grep -q '_litbake_static FALSE' "$(config_dir "$WORK/shared-prefix")/litbakeConfig.cmake" ||
    fail "the shared install's config would look for the private dependencies"

  # The exported symbols: the public API, never a dependency's code compiled
  # into litbake, never an internal function left hidden.
  if command -v nm >/dev/null 2>&1; then
    nm -DC --defined-only "$LIB" >"$OUT/exports.txt"
    grep -q 'litbake::bake_mesh(' "$OUT/exports.txt" || fail "liblitbake.so does not export litbake::bake_mesh"
    grep -q 'litbake::prepare_lighting(' "$OUT/exports.txt" || fail "liblitbake.so does not export litbake::prepare_lighting"
    if grep -q 'litbake::detail::has_repeated_index' "$OUT/exports.txt"; then
      fail "liblitbake.so exports the internal litbake::detail::has_repeated_index"
    fi
    if grep -E ' (nlohmann|tinyobj|tinygltf|glm|hwy|tbb|embree|Eigen)[:_]' "$OUT/exports.txt" | grep -v 'litbake::' >"$OUT/foreign.txt"; then
      head -n 5 "$OUT/foreign.txt"
      fail "liblitbake.so exports its dependencies' code"
    fi
    echo "package test: liblitbake.so exports $(grep -c 'litbake::' "$OUT/exports.txt") litbake symbols, no dependency's"
  fi

  echo "package test: building examples/downstream against the shared install, private dependencies hidden"
  downstream shared "$WORK/shared-prefix" "$PRIVATE_PACKAGES"
  # The link line names litbake's shared library and none of its private dependencies.
  LINK=$(grep -E -- '-o +downstream( |$)' "$WORK/shared-downstream-build.log" | tail -n 1)
  [ -n "$LINK" ] || fail "the downstream link command is not in the build log"
  case $LINK in *liblitbake.so*) ;; *) fail "the downstream does not link liblitbake.so: $LINK" ;; esac
  if printf '%s\n' "$LINK" | grep -Eq '(lib|-l)(tbb|embree3|hwy|tinyobjloader|tinygltf|png)[^ /]*( |$)'; then
    fail "the downstream's link line names a private dependency: $LINK"
  fi
  if command -v ldd >/dev/null 2>&1; then
    ldd "$WORK/shared-downstream/downstream" | grep 'liblitbake\.so' | grep -qF "$WORK/shared-prefix/" ||
      fail "the downstream does not load the installed liblitbake.so"
  fi
  echo "package test: shared consumer: same bytes as the CLI"
}

# --- 3. the core alone -------------------------------------------------------
core_only() {
  build_libraries core OFF ON litbake
  prefix=$WORK/core-prefix
  [ -n "$(find "$prefix" -name 'liblitbake.so')" ] || fail "liblitbake.so is not installed (core)"
  extra=$(find "$prefix" -name 'liblitbake_*' -o -name render.h -o -name image.h -o -name compare.h \
    -o -name info.h -o -name generate.h -o -name openmesh.h -o -name 'litbakeOpenMeshTargets*.cmake')
  [ -z "$extra" ] || fail "the core-only install has files of litbake::extras or litbake::openmesh: $extra"
  # find_package(litbake COMPONENTS extras) fails, naming the component.
  mkdir -p "$WORK/core-components"
  printf '%s\n' 'cmake_minimum_required(VERSION 3.25)' 'project(components LANGUAGES NONE)' \
    'find_package(litbake CONFIG REQUIRED COMPONENTS extras)' >"$WORK/core-components/CMakeLists.txt"
  # shellcheck disable=SC2046,SC2086
  if "$CMAKE" -S "$WORK/core-components" -B "$WORK/core-components/build" -DCMAKE_PREFIX_PATH="$prefix" \
    $(hidden ON $PRIVATE_PACKAGES) >"$WORK/core-components.log" 2>&1; then
    fail "find_package(litbake COMPONENTS extras) succeeds against the core-only install"
  fi
  grep -q 'extras' "$WORK/core-components.log" ||
    fail "find_package(litbake COMPONENTS extras) fails without naming extras (log: $WORK/core-components.log)"
  echo "package test: building examples/downstream against the core-only install, every other package hidden"
  downstream core "$prefix" "$PRIVATE_PACKAGES $BUILD_ONLY_PACKAGES $PART_PACKAGES"
  echo "package test: core-only consumer: same bytes as the CLI"
}

mkdir -p "$WORK"
if [ "$MODE" = consumer ]; then
  rm -rf "$WORK/static-prefix" "$WORK/static-downstream" "$WORK/shared-prefix" "$WORK/shared-downstream"
else
  rm -rf "$WORK/core-prefix" "$WORK/core-downstream" "$WORK/core-components"
fi
rm -rf "$OUT"
mkdir -p "$OUT"
# The CLI's output: the reference bytes.
logged "$OUT/cli.log" "$CLI" bake "$MESH" -o "$OUT/cli.ply" --scene "$SCENE" --shadows -q
if [ "$MODE" = consumer ]; then
  static_consumer
  shared_consumer
else
  core_only
fi
echo "package test: PASS"
