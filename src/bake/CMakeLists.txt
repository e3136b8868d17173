# bake: the engine (the stages every driver runs: engine, layout), its drivers
# (bake_mesh, bake_file), its options and its report.
target_sources(litbake PRIVATE
  engine.cpp
  bounces.cpp
  layout.cpp
  bake.cpp
  options.cpp
  report.cpp)
