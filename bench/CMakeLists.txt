# Benchmark programs (they print numbers; nothing here is a test).
file(GLOB LITBAKE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${LITBAKE_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(litbake_${name} ${src})
  target_link_libraries(litbake_${name} PRIVATE litbake litbake_warnings TBB::tbb nlohmann_json::nlohmann_json embree)
endforeach()
