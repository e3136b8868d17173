// io/ply_asset.h: PLY's property types, and what the PLY reader
// (ply_read.cpp) keeps of a file for the PLY writer (ply_write.cpp): every
// vertex and face property it does not replace with the bake's own, in its
// type, and the header's comment and obj_info lines (docs/pipeline.md,
// "PLY"). Internal.
#pragma once

#include <litbake/export.h>
#include <litbake/mesh.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace litbake::detail {

// The scalar types of a PLY property (Greg Turk, The PLY Polygon File
// Format): char/int8, uchar/uint8, short/int16, ushort/uint16, int/int32,
// uint/uint32, float/float32, double/float64.
enum class PlyType : std::uint8_t { i8, u8, i16, u16, i32, u32, f32, f64 };

inline std::size_t ply_type_size(PlyType t) {
  switch (t) {
    case PlyType::i8: case PlyType::u8: return 1;
    case PlyType::i16: case PlyType::u16: return 2;
    case PlyType::i32: case PlyType::u32: case PlyType::f32: return 4;
    case PlyType::f64: return 8;
  }
  return 1;
}

// One property's values for every record of its element, in the host's
// byte order (the reader swaps big-endian data, and reads ascii data into
// the type).
struct PlyColumn {
  enum Role : std::uint8_t { other, normal, texcoord };
  std::string name;
  std::string type_name, count_type_name;  // as the header spells them ("uchar", "uint8")
  PlyType type = PlyType::f32;             // a scalar's type, a list's item type
  PlyType count_type = PlyType::u8;        // lists only
  bool is_list = false;
  Role role = other;  // nx/ny/nz (not written back: the writer writes the bake's normals when asked), a texture coordinate
  std::vector<unsigned char> data;      // scalars: one value per record; lists: the items
  std::vector<std::size_t> offsets;     // lists: record i's items are [offsets[i], offsets[i + 1]) (in items)
};

struct PlyAsset final : SourceAsset {
  PlyAsset() : SourceAsset("ply") {}
  // An output fits the asset only if it is a bake of the mesh the reader
  // made (SourceAsset::vertex_count, triangle_count; bakes_mesh_of,
  // io/write_shared.h).
  std::vector<std::string> comments;  // the header's "comment ..." and "obj_info ..." lines, in order
  // The vertex element's properties other than x, y, z and the colours, in
  // the header's order.
  std::vector<PlyColumn> vertex;
  // The face element's properties other than its vertex index list, and
  // per mesh triangle its face record (Mesh::triangle_source); empty where
  // the file has no face element to keep (tristrips, or no other property).
  std::vector<PlyColumn> face;
  std::vector<std::uint32_t> triangle_face;

  // What another format's output leaves out (SourceAsset::lost_in): the
  // other vertex and face properties (texture coordinates only where that
  // format's writer writes none of a mesh's, writes_mesh_texcoords; the
  // normals are the bake's to write) and the comments.
  std::string lost_in(std::string_view format_id) const override;
};

}  // namespace litbake::detail
