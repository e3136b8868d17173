# Benchmark programs (they print numbers; nothing here is a test).
file(GLOB LITBAKE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${LITBAKE_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(litbake_${name} ${src})
  target_link_libraries(litbake_${name} PRIVATE litbake litbake_extras litbake_internal litbake_warnings TBB::tbb nlohmann_json::nlohmann_json embree)
endforeach()

# bench_kernel: litbake's kernel against Mesa llvmpipe (OSMesa), and every
# kernel variant against the double reference (tests/reference).
# bench_bake: the whole `litbake bake` against tinyobjloader + OpenMesh.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
if(TARGET litbake_bench_kernel)
  if(NOT TARGET litbake_reference)
    add_library(litbake_reference STATIC ${PROJECT_SOURCE_DIR}/tests/reference/reference_lighting.cpp)
    target_include_directories(litbake_reference PUBLIC ${PROJECT_SOURCE_DIR}/tests)
    target_link_libraries(litbake_reference PUBLIC litbake glm::glm)
  endif()
  target_link_libraries(litbake_bench_kernel PRIVATE PkgConfig::OSMESA litbake_reference)
  # --cli: the CLI's shade stage against the kernel alone.
  target_compile_definitions(litbake_bench_kernel PRIVATE LITBAKE_CLI="$<TARGET_FILE:litbake_cli>")
  add_dependencies(litbake_bench_kernel litbake_cli)
endif()
if(TARGET litbake_bench_bake)
  target_link_libraries(litbake_bench_bake PRIVATE OpenMeshCore tinyobjloader::tinyobjloader)
  target_compile_definitions(litbake_bench_bake PRIVATE LITBAKE_CLI="$<TARGET_FILE:litbake_cli>")
  add_dependencies(litbake_bench_bake litbake_cli)
endif()
# bench_library: a bake through the library against the same bake by the CLI.
if(TARGET litbake_bench_library)
  target_compile_definitions(litbake_bench_library PRIVATE LITBAKE_CLI="$<TARGET_FILE:litbake_cli>")
  add_dependencies(litbake_bench_library litbake_cli)
endif()
# bench_load: litbake's readers against the floor (the file's bytes read), and tinyobjloader's OBJ parse.
if(TARGET litbake_bench_load)
  target_link_libraries(litbake_bench_load PRIVATE tinyobjloader::tinyobjloader)
endif()
# bench_error: the surface error of point and least-squares bakes (meshes from ../shared/meshes).
if(TARGET litbake_bench_error)
  target_compile_definitions(litbake_bench_error PRIVATE LITBAKE_SOURCE_DIR_BENCH="${PROJECT_SOURCE_DIR}")
endif()
