// OBJ + MTL through tinyobjloader (float build, tinyobjloader::tinyobjloader).
//
// tinyobjloader gives positions, normals, per-`v` colours and per-face
// materials; litbake triangulates the polygons itself (tinyobjloader's own
// triangulation is a fan, wrong for concave polygons) and maps MTL terms to
// OpenGL's material (see mesh.h: Ka, Kd, Ks, Ke, Ns clamped to [0, 128], d).
#include <litbake/mesh.h>
#include <litbake/triangulate.h>

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace litbake {
namespace {

glm::vec4 rgba(const tinyobj::real_t* c, float alpha) { return glm::vec4(c[0], c[1], c[2], alpha); }

// tinyobjloader reads bytes as ASCII; a UTF-16 file would parse as nothing.
Status check_encoding(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::error("cannot open file");
  unsigned char bom[2] = {0, 0};
  in.read(reinterpret_cast<char*>(bom), 2);
  if (in.gcount() == 2 && ((bom[0] == 0xFF && bom[1] == 0xFE) || (bom[0] == 0xFE && bom[1] == 0xFF)))
    return Status::error("UTF-16 encoded OBJ is not supported (convert it to UTF-8 or ASCII)");
  return Status::success();
}

void split_warnings(const std::string& text, Warnings& out) {
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) out.push_back(line);
    start = end + 1;
  }
}

}  // namespace

Status load_obj(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  out = Mesh{};
  if (Status s = check_encoding(path); !s) return s;

  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = true;
  tinyobj::ObjReader reader;
  bool ok = false;
  try {
    ok = reader.ParseFromFile(path, config);
  } catch (const std::bad_alloc&) {
    return Status::error("out of memory while parsing OBJ");
  }
  if (!reader.Warning().empty()) split_warnings(reader.Warning(), warnings);
  if (!ok) {
    Warnings errs;
    split_warnings(reader.Error(), errs);
    return Status::error(errs.empty() ? "cannot parse OBJ" : errs.front());
  }
  if (!reader.Error().empty()) split_warnings(reader.Error(), warnings);

  const tinyobj::attrib_t& a = reader.GetAttrib();
  const std::size_t nv = a.vertices.size() / 3;
  if (nv > limits.max_vertices) return Status::error("too many vertices (" + std::to_string(nv) + ")");

  Mesh m;
  m.positions.assign(a.vertices.begin(), a.vertices.end());
  m.counts.file_vertices = nv;
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    if (!std::isfinite(m.positions[i]))
      return Status::error("vertex " + std::to_string(i / 3 + 1) + " has a non-finite coordinate");
  }
  // tinyobjloader fills colours with 1 where a `v` line has none; all-white
  // colours are the same as OpenGL's default current colour, so they are
  // treated as "no colours".
  if (a.colors.size() == a.vertices.size() &&
      std::any_of(a.colors.begin(), a.colors.end(), [](float c) { return c != 1.0f; })) {
    m.colors.resize(4 * nv);
    for (std::size_t v = 0; v < nv; ++v) {
      m.colors[4 * v] = a.colors[3 * v];
      m.colors[4 * v + 1] = a.colors[3 * v + 1];
      m.colors[4 * v + 2] = a.colors[3 * v + 2];
      m.colors[4 * v + 3] = 1.0f;
    }
  }
  const std::size_t nn = a.normals.size() / 3;
  bool any_corner_normal = false;

  for (const tinyobj::material_t& mt : reader.GetMaterials()) {
    NamedMaterial nm;
    nm.name = mt.name;
    const float d = std::clamp(float(mt.dissolve), 0.0f, 1.0f);
    nm.material.ambient = rgba(mt.ambient, d);
    nm.material.diffuse = rgba(mt.diffuse, d);
    nm.material.specular = rgba(mt.specular, d);
    nm.material.emission = rgba(mt.emission, d);
    // MTL's Ns runs 0..1000; OpenGL's GL_SHININESS is limited to [0, 128].
    nm.material.shininess = std::isfinite(mt.shininess) ? std::clamp(float(mt.shininess), 0.0f, 128.0f) : 0.0f;
    m.materials.push_back(nm);
  }
  const bool has_materials = !m.materials.empty();

  std::vector<std::uint32_t> poly, poly_normals, tri;
  std::size_t face_record = 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    const tinyobj::mesh_t& sm = shape.mesh;
    std::size_t offset = 0;
    for (std::size_t f = 0; f < sm.num_face_vertices.size(); ++f) {
      const std::size_t k = sm.num_face_vertices[f];
      poly.clear();
      poly_normals.clear();
      for (std::size_t j = 0; j < k; ++j) {
        const tinyobj::index_t& ix = sm.indices[offset + j];
        if (ix.vertex_index < 0 || std::size_t(ix.vertex_index) >= nv)
          return Status::error("face " + std::to_string(face_record + 1) + " uses vertex index " +
                               std::to_string(ix.vertex_index + 1) + ", but the file has " + std::to_string(nv) +
                               " vertices");
        poly.push_back(std::uint32_t(ix.vertex_index));
        if (ix.normal_index >= 0 && std::size_t(ix.normal_index) < nn) {
          poly_normals.push_back(std::uint32_t(ix.normal_index));
          any_corner_normal = true;
        } else {
          poly_normals.push_back(kNoNormal);
        }
      }
      const int mat = f < sm.material_ids.size() ? sm.material_ids[f] : -1;
      offset += k;
      ++m.counts.file_faces;
      if (k < 3) {
        ++m.counts.skipped_elements;
        ++face_record;
        continue;
      }
      if (k > 3) ++m.counts.polygons_triangulated;
      for (std::size_t x = 0; x < k; ++x)
        for (std::size_t y = x + 1; y < k; ++y)
          if (poly[x] == poly[y]) { ++m.counts.repeated_index_faces; x = y = k; }
      tri.clear();
      triangulate_polygon(m.positions.data(), poly.data(), k, tri);
      for (std::size_t t = 0; t < tri.size(); ++t) {
        m.triangles.push_back(tri[t]);
        // Find the corner's normal through its position in the polygon.
        std::uint32_t nidx = kNoNormal;
        for (std::size_t j = 0; j < k; ++j)
          if (poly[j] == tri[t]) { nidx = poly_normals[j]; break; }
        m.corner_normals.push_back(nidx);
      }
      for (std::size_t t = 0; t < tri.size() / 3; ++t) {
        m.triangle_source.push_back(std::uint32_t(face_record));
        if (has_materials)
          m.triangle_material.push_back(mat >= 0 && std::size_t(mat) < m.materials.size() ? mat : -1);
      }
      ++face_record;
    }
    // Points and lines are not faces: nothing to light, but say so.
    for (std::size_t l = 0; l < shape.lines.num_line_vertices.size(); ++l) ++m.counts.skipped_elements;
    for (std::size_t p = 0; p < shape.points.indices.size(); ++p) ++m.counts.skipped_elements;
  }
  if (m.counts.file_faces > limits.max_faces) return Status::error("too many faces");
  if (any_corner_normal) {
    m.normals.assign(a.normals.begin(), a.normals.end());
    for (std::size_t i = 0; i < nn; ++i) {
      const float x = m.normals[3 * i], y = m.normals[3 * i + 1], z = m.normals[3 * i + 2];
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || (x == 0 && y == 0 && z == 0))
        ++m.counts.invalid_normals;
    }
  } else {
    m.corner_normals.clear();
  }
  if (m.counts.skipped_elements > 0)
    warnings.push_back(std::to_string(m.counts.skipped_elements) + " points/lines ignored (they have no area to light)");
  if (Status s = validate_mesh(m); !s) return s;
  out = std::move(m);
  return Status::success();
}

}  // namespace litbake
