# io: getting meshes in and out, one file per format and direction
# (<format>_read.cpp, <format>_write.cpp; OBJ + MTL through tinyobjloader,
# glTF through tinygltf, PLY, OFF, STL and OpenMesh's .om by hand, see
# docs/hand-written.md), the format table with load_mesh and write_mesh
# (formats.cpp), polygon triangulation, and what the readers and writers
# share (load_shared, write_shared). Every .cpp here is built, so a new
# format's files need no line here.
file(GLOB LITBAKE_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(litbake PRIVATE ${LITBAKE_IO_SOURCES})
