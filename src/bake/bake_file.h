// bake/bake_file.h: bake_file's steps (bake.h) with the reader and the writer
// given: the format checks and messages, the input never overwritten unless
// BakeOptions::force, the load, bake_mesh, the atomic write, each timed. The
// public bake_file overloads are this with load_mesh (or the mesh in memory)
// and write_mesh; litbake_openmesh's bake_file_any and the CLI's generated
// inputs give their own, so a shared litbake exports it (docs/library.md).
// Internal.
#pragma once

#include <litbake/bake.h>
#include <litbake/export.h>
#include <litbake/mesh.h>
#include <litbake/scene.h>
#include <litbake/status.h>

#include <functional>
#include <string>

namespace litbake::detail {

using MeshReader = std::function<Status(const std::string& path, Mesh& out, Warnings& warnings)>;
using MeshWriter = std::function<Status(const std::string& path, const BakedMesh& mesh, const WriteOptions& options)>;

// `input` is read with `read` (the path is only handed to it; "" for a mesh
// that is not a file) and the bake written to `output` with `write`, which
// checks the output's format. `failed_path` as bake_file's.
[[gnu::visibility("default")]] Status bake_file_with(const std::string& input, const std::string& output,
                                                    const Scene& scene, const BakeOptions& options,
                                                    const MeshReader& read, const MeshWriter& write,
                                                    BakeReport& report, std::string& failed_path);

}  // namespace litbake::detail
