# io: getting meshes in and out. Readers (OBJ + MTL through tinyobjloader;
# PLY, OFF, STL by hand, see docs/hand-written.md), polygon triangulation,
# the PLY / OBJ / glTF writers, and the face rules every reader shares
# (load_shared).
target_sources(litbake PRIVATE
  load_mesh.cpp
  load_shared.cpp
  load_obj.cpp
  load_ply.cpp
  load_off.cpp
  load_stl.cpp
  triangulate.cpp
  export.cpp
  gltf.cpp)
