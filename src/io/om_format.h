// io/om_format.h: what litbake's .om reader (om_read.cpp) and writer
// (om_write.cpp) share about OpenMesh's binary format, as OpenMesh 9 defines
// it in OpenMesh/Core/IO/OMFormat.hh (/usr/include, Debian's libopenmesh-dev)
// and its OMReader / OMWriter read and write it. Internal.
//
// A file is a 16-byte header, then chunks, then a 2-byte end marker:
//   header: "OM", the mesh kind ('T' triangles, 'Q' quads, 'P' polygons),
//           the version (major << 5 | minor; OpenMesh 9 writes 2.2), and the
//           vertex, face and edge counts as 32-bit little-endian integers;
//   chunk:  a 16-bit little-endian chunk header (Chunk::Header below), a
//           property name where the header's name bit is set (a length byte
//           and that many bytes), then the data: one record per element of
//           the chunk's entity (vertices, faces, edges, 2 per edge for
//           half-edges, 1 for the mesh), except a custom property, whose
//           data is a type name (from version 2.2), a 32-bit byte count and
//           that many bytes;
//   end:    a chunk header whose entity is Entity_Sentinel.
// From version 2.0 the faces are half-edge topology: per half-edge its next
// half-edge, its to-vertex and its face (-1: none), per vertex an outgoing
// half-edge, per face one of its half-edges, each a signed integer of the
// chunk's size; before 2.0, each face lists its vertex indices (unsigned;
// 'P' files give each face's count first, as 16 bits).
#pragma once

#include <cstdint>

namespace litbake::detail::om {

// OMFormat.hh, Chunk::Entity.
enum Entity : unsigned { vertex = 0, mesh = 1, face = 2, edge = 4, halfedge = 6, sentinel = 7 };
// OMFormat.hh, Chunk::Type.
enum Type : unsigned { pos = 0, normal = 1, texcoord = 2, status = 3, color = 4, custom = 6, topology = 7 };

// The version OpenMesh 9 writes and the newest it reads (OMWriter's
// version_, mk_version(2, 2)).
constexpr std::uint8_t kVersion = (2 << 5) | 2;
constexpr unsigned major_version(std::uint8_t v) { return (v >> 5) & 7u; }
constexpr unsigned minor_version(std::uint8_t v) { return v & 31u; }

// OMFormat.hh, Chunk::Header, packed into 16 bits by OMFormat.cc's operator<<:
// bit 0 reserved, 1 name, 2-4 entity, 5-8 type, 9 signed, 10 float, 11-13
// dimension - 1, 14-15 size: for floats 0 = 32 bits, 1 = 64; for integers
// 0 = 8 bits, 1 = 16, 2 = 32, 3 = 64.
struct ChunkHeader {
  bool name = false;
  unsigned entity = 0, type = 0;
  bool is_signed = false, is_float = false;
  unsigned dim = 0;  // dimension - 1
  unsigned bits = 0;
};

inline ChunkHeader decode(std::uint16_t v) {
  ChunkHeader h;
  h.name = (v >> 1) & 1u;
  h.entity = (v >> 2) & 7u;
  h.type = (v >> 5) & 15u;
  h.is_signed = (v >> 9) & 1u;
  h.is_float = (v >> 10) & 1u;
  h.dim = (v >> 11) & 7u;
  h.bits = (v >> 14) & 3u;
  return h;
}

inline std::uint16_t encode(const ChunkHeader& h) {
  return std::uint16_t(unsigned(h.name) << 1 | h.entity << 2 | h.type << 5 | unsigned(h.is_signed) << 9 |
                       unsigned(h.is_float) << 10 | h.dim << 11 | h.bits << 14);
}

// Bytes of one integer of a topology chunk (an Integer_Size).
constexpr unsigned integer_bytes(unsigned bits) { return 1u << bits; }

}  // namespace litbake::detail::om
