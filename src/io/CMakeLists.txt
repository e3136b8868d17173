# io: getting meshes in and out. Readers (OBJ + MTL through tinyobjloader;
# PLY, OFF, STL by hand, see docs/hand-written.md), polygon triangulation,
# the PLY / OBJ / glTF writers, and the face rules every reader shares
# (load_shared).
target_sources(litbake PRIVATE
  formats.cpp
  load_shared.cpp
  obj_read.cpp
  ply_read.cpp
  off_read.cpp
  stl_read.cpp
  triangulate.cpp
  ply_write.cpp
  gltf_read.cpp)
