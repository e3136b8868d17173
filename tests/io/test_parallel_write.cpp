// The writers' parallel chunks (io/write_shared.h, write_in_order): meshes
// large enough for several chunks of 16,384 records, written on 1 thread
// (which encodes the records in one pass, in order), on 2 and 4, and in an
// arena of 4 with 1 thread allowed, give the same bytes; the files read back hold the mesh; and an OBJ's statements
// (g, o, s lines kept from the input) put on both sides of the chunks' edges
// stay before the triangles they came before, one-sided and with every face
// written twice (two-sided lighting without a viewer).
#include <litbake/bake.h>
#include <litbake/export.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>

#include "io/write_shared.h"
#include "support/test_support.h"

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace litbake;
namespace fs = std::filesystem;

namespace {

// The meshes and statements below are placed for write_in_order's chunks.
static_assert(detail::kChunkRecords == 16384);

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("litbake-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// Runs `work` in an arena of `threads` threads with at most `allowed` TBB
// threads in the process (allowed < threads: the pipeline's stages all on
// fewer threads than its chunks were planned for).
template <class Work>
void with_threads(int threads, const Work& work, int allowed = 0) {
  tbb::global_control allow(tbb::global_control::max_allowed_parallelism,
                            std::size_t(allowed > 0 ? allowed : threads));
  tbb::task_arena arena(threads);
  arena.execute(work);
}

// 50,000 vertices (4 chunks and a part) and 100,000 triangles (7 chunks and
// a part), with normals, AO and texture coordinates, colours partly outside
// [0, 1].
BakedMesh large_baked() {
  std::mt19937 g(7);
  std::uniform_real_distribution<float> u(-10, 10), c(-0.2f, 1.2f), unit(0, 1);
  BakedMesh m;
  const std::size_t nv = 50000, nt = 100000;
  for (std::size_t i = 0; i < 3 * nv; ++i) m.positions.push_back(u(g));
  for (std::size_t i = 0; i < 3 * nv; ++i) m.normals.push_back(u(g) / 10);
  for (std::size_t i = 0; i < 4 * nv; ++i) m.colors.push_back(c(g));
  for (std::size_t i = 0; i < nv; ++i) m.ao.push_back(unit(g));
  for (std::size_t i = 0; i < 2 * nv; ++i) m.texcoords.push_back(unit(g));
  std::uniform_int_distribution<std::uint32_t> vi(0, std::uint32_t(nv - 1));
  for (std::size_t i = 0; i < 3 * nt; ++i) m.triangles.push_back(vi(g));
  return m;
}

struct Case {
  const char* file;
  bool ascii, float_colors;
};

}  // namespace

TEST(ParallelWrite, ChunksGiveTheBytesOfOnePassAndReadBack) {
  const fs::path d = temp_dir("pwrite");
  const BakedMesh m = large_baked();
  for (const Case& c : {Case{"b.ply", false, false}, Case{"f.ply", false, true}, Case{"a.ply", true, false},
                        Case{"af.ply", true, true}, Case{"m.obj", false, false}}) {
    SCOPED_TRACE(c.file);
    WriteOptions o;
    o.normals = true;
    o.ascii = c.ascii;
    o.colors = c.float_colors ? ColorType::float32 : ColorType::uchar;
    std::string one;
    for (const auto& [threads, allowed] : {std::pair{1, 1}, std::pair{2, 2}, std::pair{4, 4}, std::pair{4, 1}}) {
      const fs::path p = d / (std::to_string(threads) + "-" + std::to_string(allowed) + c.file);
      Status st;
      with_threads(threads, [&] { st = write_mesh(p.string(), m, o); }, allowed);
      ASSERT_TRUE(st.ok) << st.message;
      const std::string bytes = bytes_of(p);
      if (threads == 1) one = bytes;
      else
        EXPECT_TRUE(bytes == one) << threads << " threads (" << allowed << " allowed): " << bytes.size()
                                  << " bytes against " << one.size();
    }
    Mesh back;
    Warnings w;
    const Status st = load_mesh((d / (std::string("4-4") + c.file)).string(), back, w);
    ASSERT_TRUE(st.ok) << st.message;
    ASSERT_EQ(back.vertex_count(), m.vertex_count());
    EXPECT_EQ(back.triangles, m.triangles);
    EXPECT_EQ(back.positions, m.positions);  // shortest round-trip text, or the floats themselves
    EXPECT_EQ(back.normals, m.normals);
    ASSERT_EQ(back.colors.size(), m.colors.size());
    const bool obj = c.file[std::string(c.file).size() - 1] == 'j';
    std::size_t off = 0;
    for (std::size_t v = 0; v < m.vertex_count(); ++v)
      for (int k = 0; k < (obj ? 3 : 4); ++k) {
        const float want = m.colors[4 * v + k], got = back.colors[4 * v + k];
        off += c.float_colors ? got != want : quantize_unorm8(got) != quantize_unorm8(want);
      }
    EXPECT_EQ(off, 0u);
  }
  fs::remove_all(d);
}

TEST(ParallelWrite, ObjStatementsStayBeforeTheirTrianglesAcrossChunks) {
  // A 200 x 200 grid (79,202 triangles: 4 chunks and a part), one face
  // record per triangle, with statements before triangles 0, 16,383, 16,384
  // (a chunk's first), 16,385 and 32,768 (two at once), and after the last.
  const fs::path d = temp_dir("pwrite-obj");
  const int n = 200;
  const std::size_t nt = 2 * std::size_t(n - 1) * std::size_t(n - 1);
  const std::vector<std::pair<std::size_t, std::string>> statements = {
      {0, "o grid"}, {16383, "g before_edge"}, {16384, "g at_edge"}, {16385, "s 1"},
      {32768, "g second_edge"}, {32768, "s off"}, {nt, "g after_last"}};
  std::ostringstream obj;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) obj << "v " << x << ' ' << y << " 0\n";
  std::size_t t = 0, s = 0;
  const auto put_statements = [&] {
    for (; s < statements.size() && statements[s].first == t; ++s) obj << statements[s].second << '\n';
  };
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      const int v = y * n + x + 1;
      for (const auto& f : {std::array<int, 3>{v, v + 1, v + n + 1}, std::array<int, 3>{v, v + n + 1, v + n}}) {
        put_statements();
        obj << "f " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
        ++t;
      }
    }
  put_statements();
  ASSERT_EQ(t, nt);
  ASSERT_EQ(s, statements.size());
  { std::ofstream(d / "grid.obj") << obj.str(); }

  for (bool two_sided : {false, true}) {
    SCOPED_TRACE(two_sided ? "two-sided" : "one-sided");
    Scene scene;
    scene.light_model.two_side = two_sided;
    std::string one;
    for (int threads : {1, 4}) {
      const fs::path out = d / ("out" + std::to_string(threads) + (two_sided ? "-2" : "-1") + ".obj");
      BakeOptions opt;
      opt.threads = threads;
      BakeReport report;
      std::string failed;
      Status st;
      with_threads(threads, [&] { st = bake_file((d / "grid.obj").string(), out.string(), scene, opt, report, failed); });
      ASSERT_TRUE(st.ok) << st.message;
      const std::string bytes = bytes_of(out);
      if (threads == 1) {
        one = bytes;
        continue;
      }
      EXPECT_TRUE(bytes == one) << bytes.size() << " bytes against " << one.size();
      // Each statement after as many face lines as triangles came before it
      // (twice as many with the back copies), in the input's order.
      std::istringstream lines(bytes);
      std::string line;
      std::size_t faces = 0, next = 0;
      while (std::getline(lines, line)) {
        if (line.rfind("f ", 0) == 0) {
          ++faces;
          continue;
        }
        if (next < statements.size() && line == statements[next].second) {
          EXPECT_EQ(faces, (two_sided ? 2 : 1) * statements[next].first) << line;
          ++next;
        }
      }
      EXPECT_EQ(next, statements.size());
      EXPECT_EQ(faces, (two_sided ? 2 : 1) * nt);
    }
  }
  fs::remove_all(d);
}
