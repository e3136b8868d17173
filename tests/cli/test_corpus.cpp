// The corpus run: `litbake info` and `litbake bake` over every mesh
// file of ../shared/meshes and over the OBJ, PLY, OFF and STL files of
// Debian's assimp-testmodels (/usr/share/assimp/models), each compared with
// tests/corpus_outcomes.tsv:
//
//   root:path <TAB> ok    <TAB> triangles  (T: counted independently of the
//                                           loaders, see the .tsv's header)
//   root:path <TAB> error <TAB> a substring of the one-line message
//
// ok: both commands exit 0; info reports that many triangles; the baked PLY's
// header has that many faces and every face's corners carry a colour (with
// the scene's material no lit colour is below the global ambient 0.04, i.e.
// byte 10, and alpha is 255: a face re-added without its colours, as a
// half-edge library does around non-manifold edges, would show 0).
// error: both exit 1 with exactly one stderr line
// "litbake: error: <path>: <reason>", and the bake leaves neither an output
// nor a temporary behind.
// Each command runs in a child with a 4 GiB address-space limit (or, under
// AddressSanitizer, ASan's own 4 GiB allocation limit) and a CPU limit, so a
// header that claims 3.5e11 vertices must fail without allocating them.
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

constexpr bool kAsan = litbake::test::kAddressSanitizer;

using Result = litbake::test::ChildResult;
using litbake::test::slurp;

// Runs argv in a child with the memory and CPU limits above.
Result run_limited(const std::vector<std::string>& argv, const fs::path& scratch) {
  return litbake::test::run_child(argv, (scratch / "stdout").string(), (scratch / "stderr").string(), [] {
    if (kAsan) {
      ::setenv("ASAN_OPTIONS", "max_allocation_size_mb=4096:allocator_may_return_null=1:detect_leaks=0", 1);
    } else {
      const rlimit as{4ull << 30, 4ull << 30};
      ::setrlimit(RLIMIT_AS, &as);
    }
    const rlimit cpu{600, 600};
    ::setrlimit(RLIMIT_CPU, &cpu);
  });
}

struct Row {
  std::string root, rel, outcome, expected;
  int line = 0;
};

std::vector<Row> read_table() {
  std::vector<Row> rows;
  std::ifstream f(litbake::test::project_path("tests/corpus_outcomes.tsv"));
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> col;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, '\t')) col.push_back(c);
    if (col.size() != 3) {
      ADD_FAILURE() << "corpus_outcomes.tsv line " << n << ": expected 3 tab-separated columns";
      continue;
    }
    Row r;
    const auto colon = col[0].find(':');
    r.root = col[0].substr(0, colon);
    r.rel = col[0].substr(colon + 1);
    r.outcome = col[1];
    r.expected = col[2];
    r.line = n;
    rows.push_back(r);
  }
  return rows;
}

std::string root_dir(const std::string& root) {
  if (root == "shared") return litbake::test::shared_meshes();
  if (root == "assimp") return fs::is_directory("/usr/share/assimp/models") ? "/usr/share/assimp/models" : "";
  return "";
}

// "element face N" of a PLY header, or -1.
long long ply_faces(const std::string& ply) {
  const auto p = ply.find("\nelement face ");
  return p == std::string::npos ? -1 : std::atoll(ply.c_str() + p + 14);
}

// The record layout of a binary PLY written by litbake: each element's
// fixed-size scalar properties and the face element's index list, from the
// header (a bake keeps the input's other properties after its own).
struct PlyRecords {
  std::size_t vertex_size = 0, red = 0;      // bytes per vertex; offset of `red`
  std::size_t face_size = 0, face_list = 0;  // bytes per face (3 indices); offset of the list
  std::string error;
};

std::size_t scalar_size(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "double" || type == "float64") return 8;
  return 4;
}

PlyRecords ply_records(const std::string& header) {
  PlyRecords r;
  std::istringstream in(header);
  std::string line, element;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key, a, b, c, d;
    ls >> key >> a >> b >> c >> d;
    if (key == "element") element = a;
    if (key != "property") continue;
    std::size_t& size = element == "vertex" ? r.vertex_size : r.face_size;
    if (a == "list") {
      if (element != "face" || d != "vertex_indices" || b != "uchar" || c != "uint") r.error = "a list other than uchar uint vertex_indices";
      r.face_list = size;
      size += 13;
    } else {
      if (element == "vertex" && b == "red") r.red = size;
      size += scalar_size(a);
    }
  }
  return r;
}

// Checks the colours of a binary PLY written by litbake with the default
// options (uchar rgba, list uchar uint): every corner of every face is lit
// (rgb >= 10, alpha 255). Returns "" or what is wrong.
std::string check_baked_colours(const std::string& ply) {
  const auto end = ply.find("end_header\n");
  if (end == std::string::npos) return "no end_header";
  const PlyRecords layout = ply_records(ply.substr(0, end));
  if (!layout.error.empty()) return layout.error;
  const auto vp = ply.find("element vertex ");
  const std::size_t nv = std::strtoull(ply.c_str() + vp + 15, nullptr, 10);
  const long long nf = ply_faces(ply);
  const std::size_t rec = layout.vertex_size, frec = layout.face_size, data = end + 11;
  if (ply.size() != data + nv * rec + std::size_t(nf) * frec) return "unexpected PLY size (options changed?)";
  for (long long f = 0; f < nf; ++f) {
    const char* face = ply.data() + data + nv * rec + std::size_t(f) * frec + layout.face_list;
    if (face[0] != 3) return "face " + std::to_string(f) + " is not a triangle";
    for (int k = 0; k < 3; ++k) {
      std::uint32_t v;
      std::memcpy(&v, face + 1 + 4 * k, 4);
      if (v >= nv) return "face " + std::to_string(f) + " has an out-of-range index";
      const unsigned char* c = reinterpret_cast<const unsigned char*>(ply.data() + data + v * rec + layout.red);
      if (c[0] < 10 || c[1] < 10 || c[2] < 10 || c[3] != 255)
        return "face " + std::to_string(f) + " corner " + std::to_string(k) + " has colour " + std::to_string(c[0]) +
               "," + std::to_string(c[1]) + "," + std::to_string(c[2]) + "," + std::to_string(c[3]);
    }
  }
  return "";
}

}  // namespace

TEST(Corpus, EveryFileLoadsWithAllItsFacesOrFailsCleanly) {
  const std::vector<Row> rows = read_table();
  ASSERT_GT(rows.size(), 90u);
  const fs::path scratch = fs::temp_directory_path() / ("litbake-corpus-" + std::to_string(::getpid()));
  fs::remove_all(scratch);
  fs::create_directories(scratch / "out");
  std::size_t ran = 0, skipped = 0;
  for (const Row& r : rows) {
    const std::string root = root_dir(r.root);
    const std::string path = root + "/" + r.rel;
    if (root.empty() || !fs::exists(path)) {
      ++skipped;
      continue;
    }
    ++ran;
    SCOPED_TRACE(r.root + ":" + r.rel + " (corpus_outcomes.tsv line " + std::to_string(r.line) + ")");
    const Result info = run_limited({LITBAKE_CLI, "info", "--json", path}, scratch);
    const std::string out = (scratch / "out" / "baked.ply").string();
    fs::remove(out);
    // --materials scene: the scene's material everywhere, so every lit
    // colour is at least the global ambient term (see check_baked_colours).
    const Result bake =
        run_limited({LITBAKE_CLI, "bake", path, "-o", out, "-q", "--materials", "scene"}, scratch);
    if (r.outcome == "ok") {
      ASSERT_EQ(info.exit_code, 0) << info.err;
      const long long want = std::atoll(r.expected.c_str());
      EXPECT_NE(info.out.find("\"triangles\": " + std::to_string(want) + ","), std::string::npos)
          << "info does not report " << want << " triangles:\n" << info.out.substr(0, 400);
      ASSERT_EQ(bake.exit_code, 0) << bake.err;
      const std::string ply = slurp(out);
      EXPECT_EQ(ply_faces(ply), want) << "faces lost or added in the bake";
      EXPECT_EQ(check_baked_colours(ply), "");
    } else {
      ASSERT_EQ(r.outcome, "error");
      for (const Result* res : {&info, &bake}) {
        EXPECT_EQ(res->exit_code, 1) << res->err;
        EXPECT_EQ(std::count(res->err.begin(), res->err.end(), '\n'), 1) << "not one line:\n" << res->err;
        EXPECT_EQ(res->err.rfind("litbake: error: " + path + ": ", 0), 0u) << res->err;
        EXPECT_NE(res->err.find(r.expected), std::string::npos) << "expected '" << r.expected << "' in: " << res->err;
      }
      EXPECT_FALSE(fs::exists(out)) << "a failed bake wrote an output";
    }
    // No temporary left beside the output, whatever happened.
    for (const auto& e : fs::directory_iterator(scratch / "out"))
      EXPECT_EQ(e.path().filename().string(), "baked.ply") << "left behind: " << e.path();
  }
  std::printf("[ corpus ] %zu files run, %zu skipped (root absent)\n", ran, skipped);
  fs::remove_all(scratch);
  if (ran == 0) GTEST_SKIP() << "neither ../shared/meshes nor /usr/share/assimp/models is present";
}
