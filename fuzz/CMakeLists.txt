# The libFuzzer targets, fuzz_<name>.cpp, built one of two ways:
#  - LITBAKE_FUZZ=ON (clang only): libFuzzer programs fuzz_<name>; see
#    docs/robustness.md ("Fuzzing") and scripts/fuzz.sh, which builds them,
#    seeds the corpora and runs each one.
#  - in a test build: fuzz_<name>_replay, the same target with replay_main.cpp
#    as its main(), and the ctest test fuzz_replay.<name> that gives it every
#    kept find, tests/regressions/fuzz_<name>-*, so that the suite (the
#    sanitizer build included) runs each find through the checks that found it.
set(LITBAKE_FUZZ_TARGETS scene obj ply bake off stl mtl gltf gltf_compressed om cli)
if(LITBAKE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LITBAKE_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang)")
  endif()
  # tinyobjloader compiled with the instrumentation, overriding the system .so.
  add_library(litbake_fuzz_tinyobj OBJECT tinyobj_impl.cpp)
  # tinygltf likewise (fuzz/tinygltf_impl.cpp); its image code stays in Debian's
  # libstb.so.0, which has no development symlink.
  add_library(litbake_fuzz_tinygltf OBJECT tinygltf_impl.cpp)
  target_link_libraries(litbake_fuzz_tinygltf PRIVATE nlohmann_json::nlohmann_json)
  find_library(LITBAKE_FUZZ_STB NAMES stb libstb.so.0 REQUIRED)
  set(_suffix "")
else()
  set(_suffix "_replay")
endif()

foreach(t ${LITBAKE_FUZZ_TARGETS})
  set(_exe fuzz_${t}${_suffix})
  add_executable(${_exe} fuzz_${t}.cpp)
  target_link_libraries(${_exe} PRIVATE litbake litbake_extras litbake_internal)
  if(LITBAKE_FUZZ)
    target_sources(${_exe} PRIVATE $<TARGET_OBJECTS:litbake_fuzz_tinyobj>)
    target_compile_options(${_exe} PRIVATE -fsanitize=fuzzer)
    target_link_options(${_exe} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(${_exe} PRIVATE replay_main.cpp)
    target_link_libraries(${_exe} PRIVATE litbake_warnings)
    file(GLOB _finds CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/regressions/fuzz_${t}-*)
    if(_finds)
      add_test(NAME fuzz_replay.${t} COMMAND ${_exe} ${_finds})
    endif()
  endif()
endforeach()

if(LITBAKE_FUZZ)
  foreach(t gltf gltf_compressed cli)
    target_sources(fuzz_${t} PRIVATE $<TARGET_OBJECTS:litbake_fuzz_tinygltf>)
    target_link_libraries(fuzz_${t} PRIVATE ${LITBAKE_FUZZ_STB})
  endforeach()
endif()

target_link_libraries(fuzz_gltf_compressed${_suffix} PRIVATE nlohmann_json::nlohmann_json)

# The CLI: its sources with main() renamed (fuzz/cli_main.cpp includes main.cpp).
target_sources(fuzz_cli${_suffix} PRIVATE cli_main.cpp
  ${PROJECT_SOURCE_DIR}/src/cli/outputs.cpp
  ${PROJECT_SOURCE_DIR}/src/cli/cmd_bake.cpp ${PROJECT_SOURCE_DIR}/src/cli/cmd_info.cpp
  ${PROJECT_SOURCE_DIR}/src/cli/cmd_render.cpp ${PROJECT_SOURCE_DIR}/src/cli/cmd_compare.cpp)
target_sources(fuzz_cli${_suffix} PRIVATE ${PROJECT_SOURCE_DIR}/src/cli/bake_args.cpp)
target_link_libraries(fuzz_cli${_suffix} PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)
