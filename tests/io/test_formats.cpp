// tests/io/test_formats.cpp: the format table (litbake/formats.h) called
// directly: its rows against the table docs/pipeline.md ("Formats") shows,
// the look-ups by id, by path (case, no extension, double extensions, hidden
// files, folders) and by content (every content rule, the byte order mark,
// the rows' order), and the words made from the rows.
#include <litbake/export.h>
#include <litbake/formats.h>
#include <litbake/mesh.h>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace {

using namespace litbake;

// A row as docs/pipeline.md's table states it.
struct DocRow {
  const char* id;
  const char* name;
  const char* extension;
  bool read, write, by_content;
  bool colors, alpha, float_colors, ao, normals, texcoords, materials;
};

const DocRow kDocTable[] = {
    {"obj", "OBJ", ".obj", true, true, false, true, false, false, false, true, true, true},
    {"ply", "PLY", ".ply", true, true, true, true, true, true, true, true, true, false},
    {"off", "OFF", ".off", true, false, true, true, true, true, false, true, false, false},
    {"stl", "STL", ".stl", true, false, true, false, false, false, false, false, false, false},
    {"gltf", "glTF", ".gltf", true, true, false, true, true, true, true, true, true, true},
    {"glb", "GLB", ".glb", true, true, true, true, true, true, true, true, true, true},
    {"om", ".om", ".om", true, true, true, true, false, false, false, true, false, false},
};

std::string id_of(const FormatInfo* f) { return f ? std::string(f->id) : "(none)"; }

}  // namespace

TEST(Formats, RowsAreTheDocumentedTableInOrder) {
  const std::span<const FormatInfo> rows = mesh_formats();
  ASSERT_EQ(rows.size(), std::size(kDocTable));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const FormatInfo& f = rows[i];
    const DocRow& d = kDocTable[i];
    SCOPED_TRACE(d.id);
    EXPECT_EQ(f.id, d.id);
    EXPECT_EQ(f.name, d.name);
    ASSERT_EQ(f.extensions.size(), 1u);
    EXPECT_EQ(f.extensions[0], d.extension);
    EXPECT_EQ(f.read, d.read);
    EXPECT_EQ(f.write, d.write);
    EXPECT_EQ(f.matches_content != nullptr, d.by_content);
    EXPECT_EQ(!f.content_rule.empty(), d.by_content);  // a rule in words exactly where there is a rule
    EXPECT_EQ(f.carries.colors, d.colors);
    EXPECT_EQ(f.carries.alpha, d.alpha);
    EXPECT_EQ(f.carries.float_colors, d.float_colors);
    EXPECT_EQ(f.carries.ao, d.ao);
    EXPECT_EQ(f.carries.normals, d.normals);
    EXPECT_EQ(f.carries.texcoords, d.texcoords);
    EXPECT_EQ(f.carries.materials, d.materials);
    // Each row is the one its id and its extension find.
    EXPECT_EQ(format_named(d.id), &f);
    EXPECT_EQ(format_for_path(std::string("mesh") + d.extension), &f);
  }
}

TEST(Formats, NamedTakesTheExactId) {
  EXPECT_EQ(id_of(format_named("ply")), "ply");
  EXPECT_EQ(id_of(format_named("glb")), "glb");
  for (const char* other : {"", "PLY", "Ply", ".ply", "ply ", "gl", "gltf2", "openmesh", "OM"})
    EXPECT_EQ(format_named(other), nullptr) << "'" << other << "'";
}

TEST(Formats, ForPathComparesTheLastExtensionInLowerCase) {
  const std::pair<const char*, const char*> cases[] = {
      {"M.PLY", "ply"},
      {"dir/B.GlTf", "gltf"},
      {"a b/c d.Obj", "obj"},
      {"/abs/path/x.om", "om"},
      {"x.OM", "om"},
      {"scan.STL", "stl"},
      {"x.off", "off"},
      {"x.GLB", "glb"},
      // Only the last extension counts.
      {"archive.tar.ply", "ply"},
      {"mesh.ply.gz", "(none)"},
      {"mesh.obj.bak", "(none)"},
      {"mesh.glb.gltf", "gltf"},
      // No extension, or none that names a format.
      {"mesh", "(none)"},
      {"", "(none)"},
      {"mesh.", "(none)"},
      {"mesh.xyz", "(none)"},
      {"mesh.ply ", "(none)"},
      {"mesh.plyx", "(none)"},
      // A file whose whole name is ".ply" has no extension (a hidden file),
      // and a folder's extension is not the file's.
      {".ply", "(none)"},
      {"dir/.obj", "(none)"},
      {"dir.ply/mesh", "(none)"},
      {"dir.ply/", "(none)"},
  };
  for (const auto& [path, id] : cases) EXPECT_EQ(id_of(format_for_path(path)), id) << "'" << path << "'";
}

TEST(Formats, ForContentFollowsEachRule) {
  const std::pair<std::string, const char*> cases[] = {
      // starts with "ply"
      {"ply\nformat ascii 1.0\n", "ply"},
      {"ply", "ply"},
      {"PLY\n", "(none)"},
      {" ply\n", "(none)"},
      // "OFF" among the first 8 bytes
      {"OFF\n3 1 0\n", "off"},
      {"COFF\n", "off"},
      {"NOFF", "off"},
      {"STCNOFF\n", "off"},
      {"     OFF", "off"},
      {"      OFF", "(none)"},  // the keyword's last byte is the 9th
      {"1234567OFF", "(none)"},
      {"off\n", "(none)"},
      // the first word is "solid", in any case, after blanks
      {"solid cube\n", "stl"},
      {"SOLID", "stl"},
      {"SoLiD x", "stl"},
      {" \t\r\nsolid", "stl"},
      {"soli", "(none)"},
      {"  soli", "(none)"},
      {"xsolid", "(none)"},
      // starts with "glTF" (the GLB magic)
      {std::string("glTF\x02\x00\x00\x00", 8), "glb"},
      {"gltf", "(none)"},
      {"GLTF", "(none)"},
      // starts with "OM" and T, Q or P
      {"OMT", "om"},
      {"OMQ\x02", "om"},
      {"OMP", "om"},
      {"OM", "(none)"},
      {"OMX", "(none)"},
      {"om T", "(none)"},
      // Nothing, or text of no format (an OBJ and a .gltf have no rule).
      {"", "(none)"},
      {"v 0 0 0\nf 1 2 3\n", "(none)"},
      {"{\"asset\": {\"version\": \"2.0\"}}", "(none)"},
  };
  for (const auto& [head, id] : cases) EXPECT_EQ(id_of(format_for_content(head)), id) << "'" << head << "'";
}

TEST(Formats, ForContentAsksTheRowsInOrder) {
  // A head two rules accept gets the earlier row: "ply" before "OFF",
  // "OFF" before "solid".
  EXPECT_EQ(id_of(format_for_content("plyOFF")), "ply");
  EXPECT_EQ(id_of(format_for_content("solidOFF")), "off");
  EXPECT_EQ(id_of(format_for_content("OMTOFF")), "off");
  EXPECT_EQ(id_of(format_for_content("solid OFF")), "stl");  // the keyword's last byte is the 9th
}

TEST(Formats, ForContentTakesTheHeadAfterTheByteOrderMark) {
  // The caller removes a UTF-8 byte order mark (load_mesh does, then asks);
  // one left in is part of the head, and no rule starts with it.
  const std::string bom = "\xEF\xBB\xBF";
  EXPECT_EQ(format_for_content(bom + "ply\n"), nullptr);
  EXPECT_EQ(format_for_content(bom + "solid x\n"), nullptr);
  EXPECT_EQ(id_of(format_for_content(bom + "OFF\n")), "off");  // "OFF" is still among the first 8 bytes
  // load_mesh removes it before asking: an ASCII STL after a byte order
  // mark, in a file whose extension names no format, is read as STL.
  litbake::test::TestDir d("formats-bom");
  const std::string path = d / "mesh.dat";
  {
    std::ofstream f(path, std::ios::binary);
    f << bom << "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
      << "endfacet\nendsolid t\n";
  }
  Mesh m;
  Warnings w;
  const Status s = load_mesh(path, m, w);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 1, 2}));
  EXPECT_EQ(m.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}));
}

TEST(Formats, ListsInTableOrder) {
  const auto all = [](const FormatInfo&) { return true; };
  const auto none = [](const FormatInfo&) { return false; };
  EXPECT_EQ(format_list(all, FormatWord::extension), ".obj, .ply, .off, .stl, .gltf, .glb or .om");
  EXPECT_EQ(format_list(all, FormatWord::name, "and"), "OBJ, PLY, OFF, STL, glTF, GLB and .om");
  EXPECT_EQ(format_list(none, FormatWord::name), "");
  EXPECT_EQ(format_list([](const FormatInfo& f) { return f.id == "ply"; }, FormatWord::name), "PLY");
  EXPECT_EQ(format_list([](const FormatInfo& f) { return f.id == "obj" || f.id == "om"; }, FormatWord::extension),
            ".obj or .om");
  EXPECT_EQ(format_list([](const FormatInfo& f) { return f.write && f.carries.alpha; }, FormatWord::name, "and"),
            "PLY, glTF and GLB");
  EXPECT_EQ(format_list([](const FormatInfo& f) { return !f.write; }, FormatWord::name, "nor"), "OFF nor STL");
}

TEST(Formats, ExtensionsAndUnknownFormatMessages) {
  EXPECT_EQ(format_extensions(FormatUse::read), ".obj, .ply, .off, .stl, .gltf, .glb or .om");
  EXPECT_EQ(format_extensions(FormatUse::write), ".obj, .ply, .gltf, .glb or .om");
  EXPECT_EQ(unknown_format_message(FormatUse::read),
            "unknown mesh format (expected .obj, .ply, .off, .stl, .gltf, .glb or .om)");
  EXPECT_EQ(unknown_format_message(FormatUse::write), "unknown output format (expected .obj, .ply, .gltf, .glb or .om)");
  // The messages load_mesh and write_mesh give.
  litbake::test::TestDir d("formats-unknown");
  const std::string text = d / "notes.txt";
  {
    std::ofstream f(text, std::ios::binary);
    f << "hello\n";
  }
  Mesh m;
  Warnings w;
  EXPECT_EQ(load_mesh(text, m, w).message, unknown_format_message(FormatUse::read));
  BakedMesh baked;
  baked.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  baked.triangles = {0, 1, 2};
  baked.colors.assign(12, 1.0f);
  for (const char* out : {"out.stl", "out.off", "out.txt", "out"}) {
    EXPECT_EQ(write_mesh(d / out, baked, {}).message, unknown_format_message(FormatUse::write)) << out;
    EXPECT_FALSE(std::filesystem::exists(d / out)) << out;
  }
}
