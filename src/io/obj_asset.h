// io/obj_asset.h: what the OBJ reader (obj_read.cpp) keeps of a file for
// the OBJ writer (obj_write.cpp) beyond the arrays a bake reads: the texture
// coordinate and normal records with each triangle corner's, the groups,
// objects, smoothing groups and material uses in their places, and the
// material libraries as they were read. The writer writes them back around
// the baked colours (docs/pipeline.md, "OBJ"). Internal.
#pragma once

#include <litbake/export.h>
#include <litbake/mesh.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace litbake::detail {

struct ObjAsset final : SourceAsset {
  ObjAsset() : SourceAsset("obj") {}

  // An output fits the asset only if it is a bake of the mesh the reader
  // made (SourceAsset::vertex_count, triangle_count; fits_obj_asset).
  std::vector<float> texcoords;  // every `vt` record: u v
  std::vector<float> normals;    // every `vn` record (NaN for one written non-finite)
  // Per mesh triangle corner, the record its `f` corner names (kNoNormal:
  // none); empty where no corner names one.
  std::vector<std::uint32_t> corner_texcoords, corner_normals;
  // g, o, s and usemtl lines, each written before mesh triangle `triangle`
  // (the first triangle of the face record after it), in file order.
  struct Statement {
    std::size_t triangle = 0;
    std::string text;
  };
  std::vector<Statement> statements;
  // Every material library read, in the order `mtllib` named them.
  struct Library {
    std::string name;  // as `mtllib` gives it
    std::string path;  // as it was opened (the OBJ's folder, then the name)
    std::string text;  // its bytes, a UTF-8 byte order mark removed
  };
  std::vector<Library> libraries;
  std::string path;  // the OBJ file, as it was opened

  // What another format's output leaves out (SourceAsset::lost_in): the
  // g/o, s and usemtl lines, the material libraries, and the texture
  // coordinates where that format's writer writes none of a mesh's
  // (writes_mesh_texcoords); the vn records are the normals the bake
  // lights with, and written as its normals where asked.
  std::string lost_in(std::string_view format_id) const override;
};

// The image a texture statement (map_Kd, bump, ...) of the library at
// `library_path` names with `name`: a backslash read as a folder separator
// (MTL files written on Windows: assimp's spider.mtl names
// ".\SpiderTex.jpg"), an absolute name as it is, a relative one in the
// library's folder.
inline std::string mtl_texture_image(const std::string& library_path, std::string name) {
  for (char& c : name)
    if (c == '\\') c = '/';
  if (!name.empty() && name[0] == '/') return name;
  const auto slash = library_path.find_last_of('/');
  return slash == std::string::npos ? name : library_path.substr(0, slash + 1) + name;
}

// The ObjAsset of `mesh` when it is a bake of the mesh the asset was read
// with: output vertex i is mesh vertex source[i] (all within the asset's
// vertices) and output triangle t is mesh triangle t (with faces_per_side,
// t and t + n/2 are its front and back); null otherwise (another format's
// asset, or a refined mesh).
const ObjAsset* fits_obj_asset(const BakedMesh& mesh);

// The material library write_obj writes beside an OBJ output `output` when
// the mesh has an asset with libraries: the output with the extension .mtl
// ("out/a.obj" -> "out/a.mtl").
std::string obj_library_path(const std::string& output);

}  // namespace litbake::detail
