// genmesh: writes the procedural meshes of generate.h as PLY files (positions
// and analytic normals), e.g. the bundled meshes/*.ply.
//   litbake_genmesh uvsphere RINGS SEGMENTS OUT.ply
//   litbake_genmesh icosphere LEVEL OUT.ply
//   litbake_genmesh torus NU NV OUT.ply
//   litbake_genmesh plane N OUT.ply
#include <litbake/generate.h>

#include <cstdio>
#include <cstdlib>
#include <string>

static int write_ply(const litbake::Mesh& m, const char* path, bool ascii) {
  std::FILE* f = std::fopen(path, "wb");
  if (!f) { std::fprintf(stderr, "genmesh: error: %s: cannot open\n", path); return 1; }
  std::fprintf(f, "ply\nformat %s 1.0\ncomment made by litbake_genmesh (analytic normals)\n",
               ascii ? "ascii" : "binary_little_endian");
  std::fprintf(f, "element vertex %zu\nproperty float x\nproperty float y\nproperty float z\n", m.vertex_count());
  std::fprintf(f, "property float nx\nproperty float ny\nproperty float nz\n");
  std::fprintf(f, "element face %zu\nproperty list uchar uint vertex_indices\nend_header\n", m.triangle_count());
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    if (ascii) {
      std::fprintf(f, "%.9g %.9g %.9g %.9g %.9g %.9g\n", m.positions[3 * v], m.positions[3 * v + 1],
                   m.positions[3 * v + 2], m.normals[3 * v], m.normals[3 * v + 1], m.normals[3 * v + 2]);
    } else {
      std::fwrite(&m.positions[3 * v], 4, 3, f);
      std::fwrite(&m.normals[3 * v], 4, 3, f);
    }
  }
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    if (ascii) {
      std::fprintf(f, "3 %u %u %u\n", m.triangles[3 * t], m.triangles[3 * t + 1], m.triangles[3 * t + 2]);
    } else {
      const unsigned char three = 3;
      std::fwrite(&three, 1, 1, f);
      std::fwrite(&m.triangles[3 * t], 4, 3, f);
    }
  }
  return std::fclose(f) == 0 ? 0 : 1;
}

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: litbake_genmesh uvsphere R S OUT | icosphere L OUT | torus NU NV OUT | plane N OUT [--ascii]\n");
    return 2;
  }
  const std::string kind = argv[1];
  const bool ascii = std::string(argv[argc - 1]) == "--ascii";
  const int last = ascii ? argc - 2 : argc - 1;
  litbake::Mesh m;
  if (kind == "uvsphere" && last == 4) m = litbake::make_uv_sphere(std::atoi(argv[2]), std::atoi(argv[3]));
  else if (kind == "icosphere" && last == 3) m = litbake::make_icosphere(std::atoi(argv[2]));
  else if (kind == "torus" && last == 4) m = litbake::make_torus(std::atoi(argv[2]), std::atoi(argv[3]));
  else if (kind == "plane" && last == 3) m = litbake::make_plane(std::atoi(argv[2]));
  else { std::fprintf(stderr, "genmesh: error: bad arguments\n"); return 2; }
  return write_ply(m, argv[last], ascii);
}
