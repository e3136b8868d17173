# cli: the `litbake` program. Each subcommand in its own cmd_*.cpp.
add_executable(litbake_cli main.cpp outputs.cpp bake_args.cpp cmd_bake.cpp cmd_info.cpp cmd_render.cpp cmd_compare.cpp)
set_target_properties(litbake_cli PROPERTIES OUTPUT_NAME litbake RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(litbake_cli PRIVATE litbake litbake_extras litbake_internal litbake_warnings CLI11::CLI11
  nlohmann_json::nlohmann_json)
if(LITBAKE_WITH_JEMALLOC AND NOT LITBAKE_SANITIZE AND NOT LITBAKE_FUZZ)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(JEMALLOC REQUIRED IMPORTED_TARGET jemalloc)
  target_sources(litbake_cli PRIVATE allocator.cpp)
  target_link_libraries(litbake_cli PRIVATE PkgConfig::JEMALLOC)
  target_compile_definitions(litbake_cli PRIVATE LITBAKE_JEMALLOC=1)
endif()
