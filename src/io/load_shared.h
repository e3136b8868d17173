// io/load_shared.h: what every mesh reader does the same way: counting a face
// record into LoadCounts, adding its triangles (load_shared.cpp), and turning
// exceptions into a Status. Internal.
#pragma once

#include <litbake/mesh.h>
#include <litbake/status.h>

#include <cstddef>
#include <cstdint>
#include <exception>
#include <new>
#include <string>
#include <vector>

namespace litbake::detail {

// True if the face uses one vertex index twice or more
// (LoadCounts::repeated_index_faces).
bool has_repeated_index(const std::uint32_t* face, std::size_t count);

// Counts one face record of `count` vertices (file_faces is the caller's):
// fewer than 3 is a point or line, counted as skipped, and the result is
// false; otherwise polygons of more than 3 vertices and faces with a repeated
// index are counted, and the result is true (the face gets triangles).
bool count_face(const std::uint32_t* face, std::size_t count, LoadCounts& counts);

// count_face, then the face's count - 2 triangles appended to `triangles`:
// the face itself when it has 3 vertices, triangulate_polygon's otherwise.
// False (nothing appended) for a point or line. `positions` (3 floats per
// vertex) must hold every vertex the face uses. Exported by a shared litbake
// for litbake_openmesh, which triangulates OpenMesh's polygons the same way
// (docs/library.md).
[[gnu::visibility("default")]] bool append_face_triangles(const float* positions, const std::uint32_t* face,
                                                          std::size_t count, LoadCounts& counts,
                                                          std::vector<std::uint32_t>& triangles);

// append_face_triangles on the mesh's arrays, each triangle with `record` in
// mesh.triangle_source.
void add_face(Mesh& mesh, const std::uint32_t* face, std::size_t count, std::uint32_t record);

// Runs `read()` (a reader's whole load, returning Status) with `out` emptied
// first and left empty on an exception: "out of memory while reading
// <format>" or "cannot read <format>: <what>".
template <class Read>
Status guarded_read(const char* format, Mesh& out, Read&& read) {
  out = Mesh{};
  try {
    return read();
  } catch (const std::bad_alloc&) {
    out = Mesh{};
    return Status::error(std::string("out of memory while reading ") + format);
  } catch (const std::exception& e) {
    out = Mesh{};
    return Status::error(std::string("cannot read ") + format + ": " + e.what());
  }
}

}  // namespace litbake::detail
