# Mesa (OSMesa) oracle and the OpenGL conformance suite.
# Included from tests/CMakeLists.txt where OSMesa is found (LITBAKE_WITH_OSMESA AUTO or ON).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

# The oracle: real OpenGL fixed-function lighting through OSMesa + feedback
# mode. Test-only (also usable by benchmarks as a peer).
add_library(litbake_mesa_oracle STATIC mesa_oracle.cpp)
target_include_directories(litbake_mesa_oracle PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(litbake_mesa_oracle
  PUBLIC litbake glm::glm PkgConfig::OSMESA
  PRIVATE litbake_warnings)

# The conformance suite: litbake's kernel vs Mesa vs the double reference on
# random scenes built from JSON. 35-55 s in Release on 2 cores (DRAW_USE_LLVM=0).
add_executable(litbake_conformance test_conformance.cpp)
target_link_libraries(litbake_conformance PRIVATE
  litbake_mesa_oracle litbake litbake_reference litbake_warnings GTest::gtest GTest::gtest_main)

# DRAW_USE_LLVM=0: Mesa's draw module interprets the lighting program instead
# of JIT-compiling one per lighting state (see mesa_oracle.cpp for the
# measurements). The oracle sets the same default itself when the variable is
# unset, so running the binary by hand behaves the same.
gtest_discover_tests(litbake_conformance
  DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 900 LABELS conformance ENVIRONMENT "DRAW_USE_LLVM=0")
