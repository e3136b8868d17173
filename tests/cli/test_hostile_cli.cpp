// The whole command-line surface against hostile files: every subcommand
// (info, info --json, bake -o, bake with --stats, bake --output-dir, bake
// with --stats naming its own input, render, compare) on every file that must fail of the corpus table
// (tests/corpus_outcomes.tsv), every file of tests/regressions/ and hostile
// files made here for each class of defect of docs/robustness.md; bake,
// render and compare with hostile --scene files; and side files (MTLs, glTF
// buffers and images) as outputs and as inputs, batches and gen: inputs. Each run is a child process
// limited to 4 GiB of address space (under AddressSanitizer, ASan's own 4 GiB
// allocation limit instead), 60 s of CPU and 60 s of wall time (180 s under
// ASan), two at a time. Whatever the file, the program
//   - ends by itself (no signal, no time-out) with exit code 0, 1 or 2;
//   - on failure prints exactly one error line, "litbake: error: <file>: ..."
//     naming a file of the command line or beside the input (an MTL, a glTF
//     buffer), every other stderr line being "litbake: warning: ...";
//   - leaves in its output folder only complete outputs, each one checked
//     (a mesh loads, a PNG ends with IEND, JSON parses), no temporary
//     (".NAME.litbake-XXXXXX"), and after a failure no file at all;
//   - leaves its input, and every file beside it, byte for byte as it was
//     (and refuses a --stats that names the input);
//   - holds at most 1 GiB resident (not measured under ASan).
#include <litbake/mesh.h>

#include "io/om_files.h"
#include "support/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;
using litbake::test::slurp;

namespace {

constexpr bool kAsan = litbake::test::kAddressSanitizer;

constexpr int kWallSeconds = kAsan ? 180 : 60;
constexpr rlim_t kCpuSeconds = kAsan ? 180 : 60;
constexpr unsigned kParallelRuns = 2;

// What one child run gave.
struct Outcome {
  int exit_code = -1;  // when it exited
  int signal = 0;      // when a signal ended it
  bool timed_out = false;
  long peak_rss_kb = 0;  // the child's largest resident set (getrusage's ru_maxrss)
  double seconds = 0.0;
  std::string out, err;
};

// Runs argv with the limits above. Thread-safe: the environment is built
// before fork and the child calls only async-signal-safe functions.
Outcome run_limited(const std::vector<std::string>& argv, const fs::path& out_file, const fs::path& err_file,
                    int wall_seconds) {
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "ASAN_OPTIONS=", 13) != 0) env_strings.emplace_back(*e);
  if (kAsan) env_strings.emplace_back("ASAN_OPTIONS=max_allocation_size_mb=4096:allocator_may_return_null=1:detect_leaks=0");
  std::vector<char*> envp, args;
  for (std::string& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::string out_path = out_file.string(), err_path = err_file.string();

  const pid_t pid = ::fork();
  if (pid == 0) {
    const int out_fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
    const int err_fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (out_fd < 0 || err_fd < 0 || null_fd < 0) ::_exit(126);
    ::dup2(null_fd, 0);
    ::dup2(out_fd, 1);
    ::dup2(err_fd, 2);
    if (!kAsan) {
      const rlimit as{rlim_t(4) << 30, rlim_t(4) << 30};
      ::setrlimit(RLIMIT_AS, &as);
    }
    const rlimit cpu{kCpuSeconds, kCpuSeconds};
    ::setrlimit(RLIMIT_CPU, &cpu);
    ::execve(args[0], args.data(), envp.data());
    ::_exit(127);
  }
  Outcome o;
  int status = 0;
  rusage usage{};
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + std::chrono::seconds(wall_seconds);
  for (;;) {
    const pid_t got = ::wait4(pid, &status, WNOHANG, &usage);
    if (got == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      o.timed_out = true;
      ::kill(pid, SIGKILL);
      ::wait4(pid, &status, 0, &usage);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  o.peak_rss_kb = usage.ru_maxrss;
  if (WIFEXITED(status)) o.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) o.signal = WTERMSIG(status);
  o.out = slurp(out_path);
  o.err = slurp(err_path);
  return o;
}

std::string replace_first(std::string s, const std::string& from, const std::string& to) {
  const std::size_t p = s.find(from);
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

void write_file(const fs::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

std::string u32(std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); }
std::string f32(float v) { return std::string(reinterpret_cast<const char*>(&v), 4); }

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string s;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    std::uint32_t v = std::uint32_t(std::uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) v |= std::uint32_t(std::uint8_t(bytes[i + 1])) << 8;
    if (i + 2 < bytes.size()) v |= std::uint32_t(std::uint8_t(bytes[i + 2]));
    s += k[(v >> 18) & 63];
    s += k[(v >> 12) & 63];
    s += i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    s += i + 2 < bytes.size() ? k[v & 63] : '=';
  }
  return s;
}

// Makes the hostile inputs in `dir`, several per class, and returns them.
class HostileFiles {
 public:
  explicit HostileFiles(const fs::path& dir) : dir_(dir) {
    obj();
    ply();
    off_and_stl();
    gltf();
    om();
    not_regular();
    for (const char* ext : {".obj", ".ply", ".off", ".stl", ".gltf", ".glb", ".om"}) {
      add(std::string("empty") + ext, "");
      add(std::string("one-newline") + ext, "\n");
    }
  }
  const std::vector<fs::path>& files() const { return files_; }

 private:
  void add(const std::string& name, const std::string& bytes) {
    write_file(dir_ / name, bytes);
    files_.push_back(dir_ / name);
  }
  void side(const std::string& name, const std::string& bytes) { write_file(dir_ / name, bytes); }

  // Indices beyond 32 bits, byte order marks, CR line ends, NUL and
  // vertical tabs, exponents beyond float, non-finite MTL values, an
  // mtllib naming a FIFO, a directory or /dev/zero.
  void obj() {
    const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    add("index-2pow32.obj", tri + "v 0 0 1\nf 1 2 4294967299\n");
    add("index-neg-2pow32.obj", tri + "v 0 0 1\nf 1 2 -4294967295\n");
    add("index-20-digits.obj", tri + "f 1 2 99999999999999999999\n");
    add("index-zero.obj", tri + "f 0 1 2\n");
    add("bom.obj", "\xef\xbb\xbf" + tri + "f 1 2 3\n");
    add("bom-mtllib.obj", "\xef\xbb\xbfmtllib none.mtl\n" + tri + "f 1 2 3\n");
    add("cr-hidden-nan.obj", "#\rv nan 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r");
    add("cr-only.obj", "v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r");
    add("crlf.obj", "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n");
    add("nul-line-start.obj", tri + std::string("\0f 1 2 3\n", 9) + "f 1 2 3\n");
    add("nul-in-number.obj", std::string("v 1 0\0 5\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 34));
    add("vtab-face.obj", tri + "f 1\v2 3\n");
    add("exponent-overflow.obj", "v 1e2147483648 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    add("float-overflow.obj", "v 1e39 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    add("inf.obj", "v inf 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    add("negative-too-far.obj", tri + "v 0 0 1\nf -5 1 2\n");
    add("normal-nan.obj", tri + "vn nan 0 1\nf 1//1 2//1 3//1\n");
    side("nan.mtl", "newmtl a\nKd nan inf -inf\nKa 1e39 0 0\n");
    add("mtl-nan.obj", "mtllib nan.mtl\nusemtl a\n" + tri + "f 1 2 3\n");
    ::mkfifo((dir_ / "fifo.mtl").c_str(), 0600);
    add("mtllib-fifo.obj", "mtllib fifo.mtl\nusemtl a\n" + tri + "f 1 2 3\n");
    fs::create_symlink("/dev/zero", dir_ / "zero.mtl");
    add("mtllib-dev-zero.obj", "mtllib zero.mtl\nusemtl a\n" + tri + "f 1 2 3\n");
    fs::create_directory(dir_ / "dir.mtl");
    add("mtllib-directory.obj", "mtllib dir.mtl\nusemtl a\n" + tri + "f 1 2 3\n");
    add("mtllib-not-an-mtl.obj", "mtllib ../../../../../../etc/passwd\nusemtl root\n" + tri + "f 1 2 3\n");
    add("texcoord-index-out-of-range.obj", tri + "vt 0 0\nf 1/5 2/5 3/5\n");
    add("normal-index-out-of-range.obj", tri + "vn 0 0 1\nf 1//9 2//9 3//9\n");
    add("line-of-a-megabyte.obj", tri + "f 1 2 3" + std::string(1 << 20, ' ') + "\n");
    add("usemtl-without-mtllib.obj", "usemtl a\n" + tri + "f 1 2 3\n");
  }

  // ASCII PLY whose records drift, huge counts, truncated binary data,
  // non-finite values, a BOM and CR line ends.
  void ply() {
    const auto head = [](const std::string& format, const std::string& nv, const std::string& nf) {
      return "ply\nformat " + format + " 1.0\nelement vertex " + nv +
             "\nproperty float x\nproperty float y\nproperty float z\n"
             "element face " + nf + "\nproperty list uchar int vertex_indices\nend_header\n";
    };
    const std::string ascii = head("ascii", "3", "1");
    add("ply-extra-token.ply", ascii + "0 0 0 7\n1 0 0\n0 1 0\n3 0 1 2\n");
    add("ply-missing-token.ply", ascii + "0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    add("ply-face-extra.ply", ascii + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 9\n");
    add("ply-nan.ply", ascii + "nan 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    add("ply-index-out-of-range.ply", ascii + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
    add("ply-negative-index.ply", ascii + "0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n");
    add("ply-huge-vertex-count.ply", head("ascii", "4000000000", "1") + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    add("ply-count-beyond-64-bits.ply", head("ascii", "99999999999999999999", "1") + "0 0 0\n");
    add("ply-negative-count.ply", head("ascii", "-3", "1") + "0 0 0\n");
    add("ply-bom.ply", "\xef\xbb\xbf" + ascii + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    std::string cr = ascii + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    std::replace(cr.begin(), cr.end(), '\n', '\r');
    add("ply-cr-only.ply", cr);
    add("ply-no-end-header.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n");
    const std::string le = head("binary_little_endian", "3", "1");
    const std::string verts = f32(0) + f32(0) + f32(0) + f32(1) + f32(0) + f32(0) + f32(0) + f32(1) + f32(0);
    const std::string face = std::string(1, '\3') + u32(0) + u32(1) + u32(2);
    add("ply-binary-truncated-vertices.ply", le + verts.substr(0, 20));
    add("ply-binary-truncated-face.ply", le + verts + face.substr(0, 7));
    add("ply-binary-inf.ply", le + f32(1.0f / 0.0f) + verts.substr(4) + face);
    add("ply-binary-huge-counts.ply", head("binary_little_endian", "4294967295", "4294967295") + verts + face);
    add("ply-binary-list-255.ply", le + verts + std::string(1, '\xff') + u32(0) + u32(1) + u32(2));
    add("ply-binary-index-2pow31.ply", le + verts + std::string(1, '\3') + u32(0) + u32(1) + u32(0x80000000u));
  }

  void off_and_stl() {
    add("off-huge-counts.off", "OFF\n4000000000 4000000000 0\n0 0 0\n");
    add("off-nan.off", "OFF\n3 1 0\nnan 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    add("off-bom.off", "\xef\xbb\xbfOFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    add("off-face-index-out-of-range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
    add("off-face-size-huge.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n");
    // Binary STL: a header starting with "solid", counts that do not match.
    std::string facet = f32(0) + f32(0) + f32(1);
    for (int k = 0; k < 9; ++k) facet += f32(k == 3 || k == 7 ? 1.0f : 0.0f);
    facet += std::string(2, '\0');
    std::string header = "solid binary";
    header.resize(80, ' ');
    std::string plain(80, ' ');
    add("stl-solid-binary-count-high.stl", header + u32(5) + facet + facet + facet + facet);
    add("stl-binary-count-2pow32-1.stl", plain + u32(0xffffffffu) + facet);
    add("stl-binary-truncated-facet.stl", plain + u32(1) + facet.substr(0, 30));
    add("stl-binary-header-only.stl", plain + u32(0).substr(0, 2));
    std::string nan_facet = facet;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(nan_facet.data() + 12, &nan, 4);
    add("stl-binary-nan.stl", plain + u32(1) + nan_facet);
    const std::string ascii_stl = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                                  "vertex 0 1 0\nendloop\nendfacet\nendsolid x\n";
    add("stl-ascii-bom.stl", "\xef\xbb\xbf" + ascii_stl);
    std::string cr = ascii_stl;
    std::replace(cr.begin(), cr.end(), '\n', '\r');
    add("stl-ascii-cr-only.stl", cr);
    add("stl-ascii-float-overflow.stl",
        "solid x\nfacet normal 0 0 1\nouter loop\nvertex 1e39 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
        "endloop\nendfacet\nendsolid x\n");
  }

  // An accessor count near 2^62 and one of 0, nodes that list their child
  // twice (2^30 paths through 30 levels), a node cycle, a buffer uri naming
  // a FIFO, /dev/zero or a missing file, NaN positions, a truncated GLB.
  void gltf() {
    const std::string tri = f32(0) + f32(0) + f32(0) + f32(1) + f32(0) + f32(0) + f32(0) + f32(1) + f32(0);
    const auto doc = [](const std::string& count, const std::string& nodes, const std::string& uri) {
      return "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":" + nodes +
             ",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
             "\"buffers\":[{\"byteLength\":36,\"uri\":\"" + uri + "\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":" + count +
             ",\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}]}";
    };
    const std::string data = "data:application/octet-stream;base64," + base64(tri);
    const std::string one = "[{\"mesh\":0}]";
    add("gltf-count-2pow62.gltf", doc("4611686018427387904", one, data));
    add("gltf-count-2pow64-1.gltf", doc("18446744073709551615", one, data));
    add("gltf-count-zero.gltf", doc("0", one, data));
    std::string nodes = "[";
    for (int i = 0; i < 30; ++i) nodes += "{\"children\":[" + std::to_string(i + 1) + "," + std::to_string(i + 1) + "]},";
    nodes += "{\"mesh\":0}]";
    add("gltf-doubling-nodes.gltf", doc("3", nodes, data));
    add("gltf-cycle.gltf", doc("3", "[{\"children\":[1]},{\"children\":[0],\"mesh\":0}]", data));
    add("gltf-self-child.gltf", doc("3", "[{\"children\":[0],\"mesh\":0}]", data));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    add("gltf-nan-position.gltf",
        doc("3", one, "data:application/octet-stream;base64," + base64(f32(nan) + tri.substr(4))));
    ::mkfifo((dir_ / "fifo.bin").c_str(), 0600);
    add("gltf-fifo-buffer.gltf", doc("3", one, "fifo.bin"));
    fs::create_symlink("/dev/zero", dir_ / "zero.bin");
    add("gltf-dev-zero-buffer.gltf", doc("3", one, "zero.bin"));
    add("gltf-missing-buffer.gltf", doc("3", one, "missing.bin"));
    add("gltf-directory-buffer.gltf", doc("3", one, "."));
    add("gltf-not-json.gltf", "{\"asset\":");
    add("gltf-deep-nesting.gltf", "{\"asset\":{\"version\":\"2.0\",\"extras\":" + std::string(100000, '[') +
                                      std::string(100000, ']') + "}}");
    add("gltf-buffer-view-99.gltf", replace_first(doc("3", one, data), "\"bufferView\":0", "\"bufferView\":99"));
    add("gltf-byte-length-huge.gltf", replace_first(doc("3", one, data), "\"byteLength\":36,\"uri\"",
                                                    "\"byteLength\":9223372036854775807,\"uri\""));
    add("gltf-mesh-negative.gltf", doc("3", "[{\"mesh\":-1}]", data));
    add("gltf-uri-outside.gltf", doc("3", one, "../../../../../../etc/passwd"));
    std::string json = doc("3", one, data);
    json.resize((json.size() + 3) / 4 * 4, ' ');
    const std::string glb_head = "glTF" + u32(2);
    add("glb-header-only.glb", glb_head + u32(1000));
    add("glb-json-chunk-past-end.glb",
        glb_head + u32(std::uint32_t(20 + json.size())) + u32(std::uint32_t(json.size() + 64)) + "JSON" + json);
    add("glb-length-2pow32-1.glb", glb_head + u32(0xffffffffu) + u32(4) + "JSON" + "{}  ");
  }

  // OpenMesh's .om: the classes that crash OpenMesh's own reader (a header
  // vertex count lower than the data, a face count of 0, corrupted
  // half-edges), truncations, huge counts, a version from the future, a
  // custom property claiming 4 GiB; and the valid triangle they come from.
  void om() {
    namespace om = litbake::test::om;
    const std::string tri = om::triangle_file();
    const auto with = [&](std::size_t at, const std::string& bytes) {
      return tri.substr(0, at) + bytes + tri.substr(at + bytes.size());
    };
    const auto bytes = [&](std::vector<std::pair<std::size_t, unsigned>> changes) {
      std::string s = tri;
      for (const auto& [at, value] : changes) s[at] = char(value);
      return s;
    };
    add("om-triangle.om", tri);
    add("om-vertex-count-low.om", with(4, u32(2)));
    add("om-vertex-count-zero.om", with(4, u32(0)));
    add("om-face-count-zero.om", with(8, u32(0)));
    add("om-vertex-count-huge.om", with(4, u32(0xffffffffu)));
    add("om-face-count-huge.om", with(8, u32(0xffffffffu)));
    add("om-edge-count-huge.om", with(12, u32(0xffffffffu)));
    add("om-truncated-colours.om", tri.substr(0, 60));
    add("om-no-end-marker.om", tri.substr(0, 93));
    add("om-header-only.om", tri.substr(0, 16));
    add("om-to-vertex-out-of-range.om", bytes({{68, 9}}));
    add("om-face-half-edge-out-of-range.om", bytes({{92, 200}}));
    add("om-open-cycle.om", bytes({{73, 2}}));
    add("om-two-corner-face.om", bytes({{92, 0}, {67, 1}, {70, 0}, {72, 0}}));
    add("om-version-3.om", bytes({{3, 3 << 5}}));
    om::Bytes custom;  // a named custom vertex property of type "float" claiming 4 GiB
    custom.text(tri.substr(0, 93)).chunk(0, 6, false, false, 0, 0, true).u8(1).text("q").u8(5).text("float");
    add("om-custom-property-4gib.om", custom.u32(0xffffffffu).end().s);
  }

  // Not regular files: FIFOs, links to /dev/zero and /dev/null, a directory,
  // a dangling link.
  void not_regular() {
    for (const char* name : {"fifo.obj", "fifo.ply"}) {
      ::mkfifo((dir_ / name).c_str(), 0600);
      files_.push_back(dir_ / name);
    }
    for (const char* name : {"zero.ply", "zero.obj", "zero.stl", "zero.gltf", "zero.om"}) {
      fs::create_symlink("/dev/zero", dir_ / name);
      files_.push_back(dir_ / name);
    }
    fs::create_symlink("/dev/null", dir_ / "null.ply");
    files_.push_back(dir_ / "null.ply");
    fs::create_directory(dir_ / "directory.obj");
    files_.push_back(dir_ / "directory.obj");
    fs::create_symlink(dir_ / "absent.ply", dir_ / "dangling.ply");
    files_.push_back(dir_ / "dangling.ply");
  }

  fs::path dir_;
  std::vector<fs::path> files_;
};

// Hostile scene files for --scene, beside a valid mesh.
std::vector<fs::path> make_hostile_scenes(const fs::path& dir) {
  std::vector<fs::path> files;
  const auto add = [&](const std::string& name, const std::string& bytes) {
    write_file(dir / name, bytes);
    files.push_back(dir / name);
  };
  const auto mv = [](const std::string& m) { return "{\"modelview\": " + m + "}"; };
  add("singular-modelview.json", mv("[1,0,0,0, 0,0,0,0, 0,0,1,0, 0,0,-5,1]"));
  add("upper-3x3-singular.json", mv("[0,0,0,1, 0,0,1,0, 0,1,0,0, 1,0,0,0]"));  // the 4x4 is a permutation
  add("eye-beyond-1e18.json", mv("[1,0,0,0, 0,1,0,0, 0,0,1,0, 1e30,0,-5,1]"));
  add("nan-light.json", "{\"lights\": [{\"diffuse\": [1e400, 0, 0, 1]}]}");
  add("zero-modelview.json", mv("[0,0,0,0, 0,0,0,0, 0,0,0,0, 0,0,0,0]"));
  add("tiny-scale-modelview.json", mv("[1e-30,0,0,0, 0,1e-30,0,0, 0,0,1e-30,0, 0,0,-5,1]"));
  add("w-row-zero-modelview.json", mv("[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,-5,0]"));
  add("overflow-number.json", mv("[1e400,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,-5,1]"));
  add("not-json.json", "{\"modelview\": [");
  add("bom.json", "\xef\xbb\xbf{}");
  add("empty.json", "");
  add("deep-nesting.json", "{\"lights\": " + std::string(100000, '[') + std::string(100000, ']') + "}");
  ::mkfifo((dir / "fifo.json").c_str(), 0600);
  files.push_back(dir / "fifo.json");
  fs::create_symlink("/dev/zero", dir / "zero.json");
  files.push_back(dir / "zero.json");
  fs::create_directory(dir / "directory.json");
  files.push_back(dir / "directory.json");
  return files;
}

// The must-fail files of the corpus table that are present here.
std::vector<fs::path> corpus_error_files() {
  std::vector<fs::path> files;
  std::ifstream f(litbake::test::project_path("tests/corpus_outcomes.tsv"));
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string file, outcome;
    std::getline(ss, file, '\t');
    std::getline(ss, outcome, '\t');
    if (outcome != "error") continue;
    const auto colon = file.find(':');
    const std::string tag = file.substr(0, colon);
    const std::string root = tag == "shared" ? litbake::test::shared_meshes()
                             : tag == "assimp" ? std::string("/usr/share/assimp/models")
                                               : std::string();
    const fs::path p = fs::path(root) / file.substr(colon + 1);
    if (!root.empty() && fs::exists(p)) files.push_back(p);
  }
  return files;
}

std::vector<fs::path> regression_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(litbake::test::project_path("tests/regressions")))
    files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// What a path is, and its bytes where it is a regular file: a FIFO is
// never opened (that would block), a link is compared by its target.
std::string identity(const fs::path& p) {
  struct stat st {};
  if (::lstat(p.c_str(), &st) != 0) return "absent";
  if (S_ISLNK(st.st_mode)) return "link to " + fs::read_symlink(p).string();
  if (S_ISFIFO(st.st_mode)) return "fifo";
  if (S_ISDIR(st.st_mode)) return "directory";
  if (!S_ISREG(st.st_mode)) return "other";
  return "file " + std::to_string(st.st_size) + ":" + slurp(p.string());
}

// Identity of every entry of the folders holding the inputs.
std::map<fs::path, std::string> snapshot(const std::vector<fs::path>& inputs) {
  std::map<fs::path, std::string> s;
  for (const fs::path& input : inputs) {
    const fs::path dir = input.parent_path();
    for (const auto& e : fs::directory_iterator(dir)) s.emplace(e.path(), identity(e.path()));
  }
  return s;
}

// The outputs a command writes when it succeeds, and how each is checked.
enum class Output { none, mesh, png, json, report };

struct Command {
  std::string name;
  std::vector<std::string> args;  // after the subcommand; "{in}" and "{out}" replaced
  std::vector<std::pair<std::string, Output>> outputs;  // relative to {out}
  Output stdout_kind = Output::none;
  // Many-files mode ends with "litbake: baked N of M files" (docs/cli.md).
  bool many_files = false;
  // The command asks to write onto its input: it must be refused.
  bool must_fail = false;
  // A batch with one bad input: exit 1, and the good inputs' outputs
  // written (checked as a success's are).
  bool keeps_good_outputs = false;
};

std::vector<Command> commands_for_inputs() {
  const std::vector<std::string> small = {"--size", "32x24", "--samples", "1", "--threads", "1"};
  std::vector<Command> c;
  c.push_back({"info", {"info", "{in}"}, {}, Output::none});
  c.push_back({"info --json", {"info", "--json", "{in}"}, {}, Output::json});
  c.push_back({"bake -o", {"bake", "{in}", "-o", "{out}/baked.ply", "--threads", "1"}, {{"baked.ply", Output::mesh}}});
  c.push_back({"bake --stats",
               {"bake", "{in}", "-o", "{out}/baked.glb", "-q", "--shading", "flat", "--stats", "{out}/stats.json",
                "--threads", "1"},
               {{"baked.glb", Output::mesh}, {"stats.json", Output::json}}});
  c.push_back({"bake --output-dir",
               {"bake", "{in}", "--output-dir", "{out}/many", "--format", "obj", "-q", "--threads", "1"},
               {{"many/{stem}.obj", Output::mesh}},
               Output::none,
               true});
  Command onto_input{"bake --stats {in}", {"bake", "{in}", "-o", "{out}/baked.ply", "-q", "--stats", "{in}"}, {}};
  onto_input.must_fail = true;
  c.push_back(onto_input);
  Command render{"render", {"render", "{in}", "-o", "{out}/picture.png"}, {{"picture.png", Output::png}}};
  render.args.insert(render.args.end(), small.begin(), small.end());
  c.push_back(render);
  Command compare{"compare", {"compare", "{in}", "-o", "{out}/report", "-q"}, {{"report", Output::report}}};
  compare.args.insert(compare.args.end(), small.begin(), small.end());
  c.push_back(compare);
  return c;
}

std::vector<Command> commands_for_scenes(const std::string& mesh) {
  const std::vector<std::string> small = {"--size", "32x24", "--samples", "1", "--threads", "1"};
  std::vector<Command> c;
  c.push_back({"bake --scene", {"bake", mesh, "--scene", "{in}", "-o", "{out}/baked.ply", "-q", "--threads", "1"},
               {{"baked.ply", Output::mesh}}});
  Command render{"render --scene", {"render", mesh, "--scene", "{in}", "-o", "{out}/picture.png"},
                 {{"picture.png", Output::png}}};
  render.args.insert(render.args.end(), small.begin(), small.end());
  c.push_back(render);
  Command compare{"compare --scene", {"compare", mesh, "--scene", "{in}", "-o", "{out}/report", "-q"},
                  {{"report", Output::report}}};
  compare.args.insert(compare.args.end(), small.begin(), small.end());
  c.push_back(compare);
  return c;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
  return s;
}

// "" when `path` holds a complete output of that kind, else what is wrong.
std::string check_output(const fs::path& path, Output kind) {
  std::error_code ec;
  if (kind == Output::report) {
    if (!fs::is_directory(path)) return "no report folder";
    std::size_t pngs = 0;
    for (const auto& e : fs::directory_iterator(path)) {
      const std::string name = e.path().filename().string();
      if (name.ends_with(".png")) {
        ++pngs;
        if (const std::string w = check_output(e.path(), Output::png); !w.empty()) return w;
      } else if (name == "report.json") {
        if (const std::string w = check_output(e.path(), Output::json); !w.empty()) return w;
      } else if (name != "report.md") {
        return "unexpected file in the report: " + name;
      }
    }
    if (pngs == 0 || !fs::exists(path / "report.md") || !fs::exists(path / "report.json")) return "incomplete report";
    return "";
  }
  if (!fs::is_regular_file(path, ec)) return path.string() + " is missing";
  const std::string bytes = slurp(path.string());
  if (kind == Output::png) {
    if (bytes.rfind("\x89PNG\r\n\x1a\n", 0) != 0) return path.string() + " is not a PNG";
    if (bytes.size() < 12 || bytes.compare(bytes.size() - 8, 4, "IEND") != 0) return path.string() + " has no IEND";
    return "";
  }
  if (kind == Output::json) {
    const auto j = nlohmann::json::parse(bytes, nullptr, false);
    return j.is_discarded() ? path.string() + " is not complete JSON" : "";
  }
  litbake::Mesh m;
  litbake::Warnings w;
  const litbake::Status s = litbake::load_mesh(path.string(), m, w);
  if (!s.ok) return path.string() + " does not load: " + s.message;
  if (m.triangle_count() == 0) return path.string() + " has no triangles";
  return "";
}

// Every regular file under `dir`, relative to it.
std::vector<std::string> files_under(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (!e.is_directory()) names.push_back(fs::relative(e.path(), dir).string());
  std::sort(names.begin(), names.end());
  return names;
}

// The material libraries an OBJ output names (its `mtllib` lines): the
// writer's side files beside it, each of which must exist.
std::size_t side_files(const fs::path& output, std::ostringstream& problem) {
  if (output.extension() != ".obj") return 0;
  std::ifstream in(output);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("mtllib ", 0) != 0) continue;
    ++n;
    if (!fs::exists(output.parent_path() / line.substr(7))) problem << output.filename().string() << " names a missing " << line << "; ";
  }
  return n;
}

struct Job {
  fs::path input;
  const Command* command = nullptr;
  std::string program = LITBAKE_CLI;  // the harness's own test runs /bin/sh instead
  int wall_seconds = kWallSeconds;
  bool must_fail = false;  // this input must be refused by every command
};

// Memory is bounded by the input's size: the largest input here is 2.2 MB
// (assimp's pond.0.ply), and no run may hold more than this resident.
constexpr long kPeakRssLimitKb = 1024 * 1024;

struct JobResult {
  std::string problem;  // "" when every rule held
  int exit_code = -1;
  long peak_rss_kb = 0;
  double seconds = 0.0;
};

// Runs one job in `scratch` and says what is wrong with it.
JobResult run_job(const Job& job, const fs::path& scratch) {
  fs::remove_all(scratch);
  fs::create_directories(scratch / "out");
  const fs::path out = scratch / "out";
  std::vector<std::string> argv{job.program};
  for (const std::string& a : job.command->args)
    argv.push_back(replace_all(replace_all(replace_all(a, "{in}", job.input.string()), "{out}", out.string()),
                               "{dir}", job.input.parent_path().string()));
  const std::string before = identity(job.input);
  const Outcome r = run_limited(argv, scratch / "stdout", scratch / "stderr", job.wall_seconds);
  std::ostringstream problem;
  if (r.timed_out) problem << "ran past " << job.wall_seconds << " s; ";
  if (r.signal != 0) problem << "ended by signal " << r.signal << " (" << strsignal(r.signal) << "); ";
  if (!r.timed_out && r.signal == 0 && (r.exit_code < 0 || r.exit_code > 2)) problem << "exit code " << r.exit_code << "; ";
  // ASan's shadow memory and quarantine make its resident set no measure.
  if (!kAsan && r.peak_rss_kb > kPeakRssLimitKb) problem << "peak resident set " << r.peak_rss_kb << " kB; ";
  // stderr: warnings, and on failure exactly one error line naming a file
  // of the command line or one beside the input (an MTL, a glTF buffer).
  // (A success prints its summary there too, unless -q.)
  std::size_t errors = 0;
  std::string error_line;
  std::istringstream lines(r.err);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("litbake: error: ", 0) == 0) {
      ++errors;
      error_line = line;
    } else if (r.exit_code != 0 && line.rfind("litbake: warning: ", 0) != 0 &&
               !(job.command->many_files && line.rfind("litbake: baked ", 0) == 0 &&
                 line.size() > 6 && line.compare(line.size() - 6, 6, " files") == 0)) {
      problem << "stderr line that is neither an error nor a warning: '" << line.substr(0, 200) << "'; ";
    }
  }
  if (!r.err.empty() && r.err.back() != '\n') problem << "stderr does not end with a newline; ";
  if (r.exit_code == 0 && errors != 0) problem << "exit 0 with an error line; ";
  if (r.exit_code == 0 && (job.command->must_fail || job.must_fail)) problem << "exited 0 where it must fail; ";
  if (r.exit_code == 1 || r.exit_code == 2) {
    if (errors != 1) problem << errors << " error lines; ";
    const std::string named = error_line.substr(std::min(error_line.size(), std::size_t(16)));
    const bool names_input = named.rfind(job.input.string() + ": ", 0) == 0;
    const bool names_beside = named.rfind(job.input.parent_path().string() + "/", 0) == 0;
    const bool names_output = named.rfind(out.string(), 0) == 0;
    if (r.exit_code == 1 && !names_input && !names_beside && !names_output)
      problem << "the error names no file of the run: '" << error_line << "'; ";
    if (r.exit_code == 2 && error_line.find("(see litbake") == std::string::npos)
      problem << "a usage error without its pointer to --help: '" << error_line << "'; ";
  }
  // The output folder: complete outputs after success, nothing after failure.
  for (const auto& e : fs::recursive_directory_iterator(out))
    if (e.path().filename().string().find(".litbake-") != std::string::npos)
      problem << "temporary left: " << e.path().filename().string() << "; ";
  const std::vector<std::string> left = files_under(out);
  if (r.exit_code == 0 || (job.command->keeps_good_outputs && r.exit_code == 1)) {
    std::size_t expected_files = 0;
    for (const auto& [rel, kind] : job.command->outputs) {
      const fs::path p = out / replace_all(rel, "{stem}", job.input.stem().string());
      if (const std::string w = check_output(p, kind); !w.empty()) problem << w << "; ";
      expected_files += kind == Output::report ? (fs::is_directory(p) ? files_under(p).size() : 0) : 1;
      if (kind == Output::mesh) expected_files += side_files(p, problem);
    }
    if (left.size() != expected_files) problem << left.size() << " files in the output folder, " << expected_files << " expected; ";
    if (job.command->stdout_kind == Output::json && nlohmann::json::parse(r.out, nullptr, false).is_discarded())
      problem << "stdout is not complete JSON; ";
  } else {
    for (const std::string& f : left) problem << "a failed run left " << f << "; ";
  }
  if (identity(job.input) != before) problem << "the input changed; ";
  JobResult result{problem.str(), r.exit_code, r.peak_rss_kb, r.seconds};
  if (!result.problem.empty()) result.problem += "stderr: " + r.err.substr(0, 600);
  return result;
}

// Runs every job, kParallelRuns at a time, reports each problem and prints
// the exit codes per command, the largest resident set and the slowest run.
void run_all(const char* what, const std::vector<Job>& jobs, const fs::path& scratch) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<JobResult> results(jobs.size());
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> workers;
  for (unsigned w = 0; w < kParallelRuns; ++w)
    workers.emplace_back([&, w] {
      for (std::size_t i = next++; i < jobs.size(); i = next++)
        results[i] = run_job(jobs[i], scratch / ("run" + std::to_string(w)));
    });
  for (std::thread& t : workers) t.join();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::map<std::string, std::array<std::size_t, 4>> per;  // runs, exit 0, 1, 2
  std::size_t peak = 0, slowest = 0;
  // LITBAKE_HARNESS_LOG=1 prints every run's exit code and input.
  const bool log = std::getenv("LITBAKE_HARNESS_LOG") != nullptr;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    EXPECT_EQ(results[i].problem, "") << jobs[i].command->name << " " << jobs[i].input.string();
    if (log) std::printf("[ %s ] exit %d  %s  %s\n", what, results[i].exit_code, jobs[i].command->name.c_str(),
                         jobs[i].input.string().c_str());
    auto& n = per[jobs[i].command->name];
    ++n[0];
    if (results[i].exit_code >= 0 && results[i].exit_code <= 2) ++n[std::size_t(results[i].exit_code) + 1];
    if (results[i].peak_rss_kb > results[peak].peak_rss_kb) peak = i;
    if (results[i].seconds > results[slowest].seconds) slowest = i;
  }
  std::printf("[ %s ] %zu runs in %.1f s\n", what, jobs.size(), seconds);
  for (const auto& [name, n] : per)
    std::printf("[ %s ]   %-18s %4zu runs: exit 0 %zu, exit 1 %zu, exit 2 %zu\n", what, name.c_str(), n[0], n[1], n[2],
                n[3]);
  if (!jobs.empty())
    std::printf("[ %s ] largest resident set %ld kB (%s %s), slowest run %.2f s (%s %s)\n", what,
                results[peak].peak_rss_kb, jobs[peak].command->name.c_str(), jobs[peak].input.filename().c_str(),
                results[slowest].seconds, jobs[slowest].command->name.c_str(), jobs[slowest].input.filename().c_str());
}

class HostileCliSurface : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = fs::temp_directory_path() / ("litbake-surface-" + std::to_string(::getpid()));
    fs::remove_all(scratch_);
    fs::create_directories(scratch_ / "in");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(scratch_, ec);
  }
  fs::path scratch_;
};

// Every command of commands_for_inputs on every input, and every entry
// beside the inputs (an MTL, a buffer, a FIFO) as it was before.
void run_surface(const char* what, const std::vector<fs::path>& inputs, const fs::path& scratch) {
  const auto before = snapshot(inputs);
  const std::vector<Command> commands = commands_for_inputs();
  std::vector<Job> jobs;
  for (const fs::path& input : inputs)
    for (const Command& c : commands) jobs.push_back({input, &c});
  run_all(what, jobs, scratch);
  const auto after = snapshot(inputs);
  EXPECT_EQ(after.size(), before.size()) << "entries appeared beside the inputs";
  for (const auto& [path, id] : before) {
    const auto it = after.find(path);
    EXPECT_TRUE(it != after.end() && it->second == id) << path << " changed";
  }
  std::printf("[ %s ] %zu inputs\n", what, inputs.size());
}

}  // namespace

// Three tests, so that each stays well inside ctest's time-out under ASan.
TEST_F(HostileCliSurface, EverySubcommandOnEveryHostileFileMadeHere) {
  const HostileFiles made(scratch_ / "in");
  run_surface("made here", made.files(), scratch_);
}

TEST_F(HostileCliSurface, EverySubcommandOnEveryMustFailCorpusFile) {
  const std::vector<fs::path> corpus = corpus_error_files();
  if (corpus.empty()) GTEST_SKIP() << "neither ../shared/meshes nor /usr/share/assimp/models is present";
  run_surface("corpus", corpus, scratch_);
}

TEST_F(HostileCliSurface, EverySubcommandOnEveryRegressionInput) {
  const std::vector<fs::path> regressions = regression_files();
  ASSERT_GT(regressions.size(), 30u);
  run_surface("regressions", regressions, scratch_);
}

TEST_F(HostileCliSurface, BakeRenderAndCompareWithEveryHostileScene) {
  const std::vector<fs::path> scenes = make_hostile_scenes(scratch_ / "in");
  const std::string mesh = litbake::test::project_path("meshes/icosphere.ply");
  const std::string mesh_before = identity(mesh);
  const auto before = snapshot(scenes);
  const std::vector<Command> commands = commands_for_scenes(mesh);
  std::vector<Job> jobs;
  for (const fs::path& scene : scenes)
    for (const Command& c : commands) jobs.push_back({scene, &c});
  run_all("scenes", jobs, scratch_);
  EXPECT_EQ(identity(mesh), mesh_before) << "the mesh changed";
  EXPECT_EQ(snapshot(scenes), before) << "a scene file changed";
}

// A triangle whose one buffer is the file `uri`, and an image `image`
// where it is not empty.
std::string gltf_with_buffer(const std::string& uri, const std::string& image = "") {
  return "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
         "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
         "\"buffers\":[{\"byteLength\":36,\"uri\":\"" + uri + "\"}],"
         "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],"
         "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,"
         "\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}]" +
         (image.empty() ? std::string() : ",\"images\":[{\"uri\":\"" + image + "\"}]") + "}";
}

// Side files as outputs and as inputs (docs/robustness.md, "No output
// replaces an input" and "Side files"), batches with several inputs and
// gen: inputs. In in/side/mesh: b.gltf reads b.ply (its buffer) and names
// t.png (an image); m.obj reads out.obj (its MTL library); bad.obj fails.
// Every command that would write onto a side file, in one run or a batch,
// is refused before any work; a batch with one bad input bakes the others;
// every glTF whose buffer lies outside the folder (.., %2F, %2e%2e, a link
// out, an absolute path, a file: URI) is refused by every command; gen:
// specs out of range are refused. Nothing in in/side or in/side/mesh changes.
TEST_F(HostileCliSurface, SideFilesBatchesAndGeneratedInputs) {
  const fs::path side = scratch_ / "in" / "side", dir = side / "mesh";
  fs::create_directories(dir);
  const std::string tri = f32(0) + f32(0) + f32(0) + f32(1) + f32(0) + f32(0) + f32(0) + f32(1) + f32(0);
  write_file(side / "outside.bin", tri);
  write_file(side / "outside.mtl", "newmtl a\nKd 0 1 0\n");
  write_file(dir / "b.ply", tri);
  write_file(dir / "t.png", "\x89PNG\r\n\x1a\n");
  write_file(dir / "b.gltf", gltf_with_buffer("b.ply", "t.png"));
  write_file(dir / "out.obj", "newmtl a\nKd 1 0 0\n");
  const std::string triangle_obj = "usemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  write_file(dir / "m.obj", "mtllib out.obj\n" + triangle_obj);
  write_file(dir / "up-mtl.obj", "mtllib ../outside.mtl\n" + triangle_obj);
  write_file(dir / "bad.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n");
  fs::create_symlink("../outside.bin", dir / "link-out.bin");
  const std::pair<const char*, std::string> outside[] = {
      {"up-parent.gltf", "../outside.bin"},          {"up-encoded-slash.gltf", "..%2Foutside.bin"},
      {"up-encoded-dots.gltf", "%2e%2e/outside.bin"}, {"up-link.gltf", "link-out.bin"},
      {"up-absolute.gltf", (side / "outside.bin").string()},
      {"up-file-scheme.gltf", "file://" + (side / "outside.bin").string()}};
  for (const auto& [name, uri] : outside) write_file(dir / name, gltf_with_buffer(uri));
  const auto before = snapshot({side / "outside.bin", dir / "b.gltf"});

  const std::vector<std::string> small = {"--size", "32x24", "--samples", "1", "--threads", "1"};
  std::vector<Command> onto_buffer = {
      {"bake -o buffer", {"bake", "{in}", "-o", "{dir}/b.ply", "-q"}, {}},
      {"bake --output-dir buffer", {"bake", "{in}", "--output-dir", "{dir}", "--format", "ply", "-q"}, {}, Output::none,
       true},
      {"bake --stats buffer", {"bake", "{in}", "-o", "{out}/baked.ply", "-q", "--stats", "{dir}/b.ply"}, {}},
      {"render -o image", {"render", "{in}", "-o", "{dir}/t.png"}, {}}};
  onto_buffer.back().args.insert(onto_buffer.back().args.end(), small.begin(), small.end());
  std::vector<Command> onto_mtl = {
      {"bake -o mtl", {"bake", "{in}", "-o", "{dir}/out.obj", "-q"}, {}},
      {"batch onto a buffer",
       {"bake", "{in}", "{dir}/b.gltf", "gen:icosphere:1", "--output-dir", "{dir}", "--format", "ply", "-q"}, {},
       Output::none, true}};
  for (Command* c : {&onto_buffer[0], &onto_buffer[1], &onto_buffer[2], &onto_buffer[3], &onto_mtl[0], &onto_mtl[1]})
    c->must_fail = true;
  Command batch{"batch, one bad",
                {"bake", "{in}", "{dir}/bad.obj", "gen:icosphere:1", "{dir}/b.gltf", "--output-dir", "{out}/many", "-q"},
                {{"many/m.ply", Output::mesh}, {"many/icosphere-1.ply", Output::mesh}, {"many/b.ply", Output::mesh}},
                Output::none, true};
  batch.keeps_good_outputs = true;
  std::vector<Command> generated = {
      {"bake -o", {"bake", "{in}", "-o", "{out}/baked.ply", "-q", "--threads", "1"}, {{"baked.ply", Output::mesh}}},
      {"bake --stats", {"bake", "{in}", "-o", "{out}/baked.glb", "-q", "--stats", "{out}/stats.json"},
       {{"baked.glb", Output::mesh}, {"stats.json", Output::json}}},
      {"info", {"info", "{in}"}, {}, Output::none},
      {"info --json", {"info", "--json", "{in}"}, {}, Output::json},
      {"render", {"render", "{in}", "-o", "{out}/picture.png"}, {}},
      {"compare", {"compare", "{in}", "-o", "{out}/report", "-q"}, {{"report", Output::report}}}};
  generated.back().args.insert(generated.back().args.end(), small.begin(), small.end());
  Command& render_generated = generated[generated.size() - 2];
  render_generated.args.insert(render_generated.args.end(), small.begin(), small.end());
  render_generated.must_fail = true;  // render draws mesh files only: a usage error that says so
  const std::vector<Command> every = commands_for_inputs();

  std::vector<Job> jobs;
  for (const Command& c : onto_buffer) jobs.push_back({dir / "b.gltf", &c});
  for (const Command& c : onto_mtl) jobs.push_back({dir / "m.obj", &c});
  jobs.push_back({dir / "m.obj", &batch});
  for (const Command& c : every) {
    jobs.push_back({dir / "b.gltf", &c});
    jobs.push_back({dir / "m.obj", &c});
    jobs.push_back({dir / "up-mtl.obj", &c});  // the MTL outside is not read: a warning
    for (const auto& [name, uri] : outside) {
      Job j{dir / name, &c};
      j.must_fail = true;
      jobs.push_back(j);
    }
  }
  for (const Command& c : generated) {
    jobs.push_back({"gen:icosphere:1", &c});
    jobs.push_back({"gen:torus:3x4", &c});
    for (const char* spec : {"gen:icosphere:4294967298", "gen:torus:4294967299x4294967299", "gen:uvsphere:4294967296x8",
                             "gen:icosphere:-1", "gen:torus:3x4x5", "gen:uvsphere:8x18446744073709551617"}) {
      Job j{spec, &c};
      j.must_fail = true;
      jobs.push_back(j);
    }
  }
  run_all("side files", jobs, scratch_);
  EXPECT_EQ(snapshot({side / "outside.bin", dir / "b.gltf"}), before) << "a file beside the inputs changed";
}

// compare blamed the mesh for a --scene view it cannot use; it names the
// scene, as bake and render do: the lighting's refusal (an upper 3x3 with no
// inverse, so no normal matrix) and the renderer's (an eye at x = 1e30,
// beyond Embree's 1e18) alike.
TEST_F(HostileCliSurface, CompareBlamesTheSceneForAViewItCannotUse) {
  const std::vector<fs::path> scenes = make_hostile_scenes(scratch_ / "in");
  const std::string mesh = litbake::test::project_path("meshes/icosphere.ply");
  const std::pair<std::string, std::string> cases[] = {
      {"upper-3x3-singular.json", "modelview: the upper 3x3 is singular or not finite, so normals cannot be transformed"},
      {"eye-beyond-1e18.json", "the view matrix is nearly singular (its inverse has entries beyond +-1e18)"},
  };
  for (const auto& [name, reason] : cases) {
    const fs::path scene = scratch_ / "in" / name;
    const Outcome r = run_limited({LITBAKE_CLI, "compare", mesh, "--scene", scene.string(), "-o",
                                   (scratch_ / "report").string(), "-q", "--size", "32x24", "--samples", "1"},
                                  scratch_ / "stdout", scratch_ / "stderr", kWallSeconds);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.err, "litbake: error: " + scene.string() + ": " + reason + "\n");
    EXPECT_FALSE(fs::exists(scratch_ / "report"));
  }
}

// The harness itself: each kind of misbehaviour, acted by a shell script in
// the CLI's place, is reported as such.
TEST_F(HostileCliSurface, HarnessReportsEveryKindOfMisbehaviour) {
  write_file(scratch_ / "in" / "input.obj", "v 0 0 0\n");
  const Command png{"png", {}, {{"picture.png", Output::png}}};
  const std::pair<std::string, std::string> cases[] = {
      {"exit 3", "exit code 3"},
      {"kill -SEGV $$", "ended by signal 11"},
      {"sleep 5", "ran past 1 s"},
      {"echo \"litbake: error: $1: a\" >&2; echo \"litbake: error: $1: b\" >&2; exit 1", "2 error lines"},
      {"echo \"litbake: error: $1: a\" >&2; echo more >&2; exit 1", "neither an error nor a warning: 'more'"},
      {"echo \"litbake: error: /elsewhere: a\" >&2; exit 1", "the error names no file of the run"},
      {"echo 'litbake: error: bad value' >&2; exit 2", "a usage error without its pointer to --help"},
      {"printf x >> \"$1\"; echo \"litbake: error: $1: a\" >&2; exit 1", "the input changed"},
      {"touch \"$2/picture.png\"; echo \"litbake: error: $1: a\" >&2; exit 1", "a failed run left picture.png"},
      {"printf '\\211PNG\\r\\n\\032\\n' > \"$2/picture.png\"", "has no IEND"},
      {"touch \"$2/.picture.png.litbake-Ab12Cd\"", "temporary left: .picture.png.litbake-Ab12Cd"},
  };
  for (const auto& [script, expected] : cases) {
    SCOPED_TRACE(script);
    const Command c{"sh", {"-c", script, "sh", "{in}", "{out}"}, png.outputs};
    const Job job{scratch_ / "in" / "input.obj", &c, "/bin/sh", 1};
    const std::string problem = run_job(job, scratch_ / "run").problem;
    EXPECT_NE(problem.find(expected), std::string::npos) << problem;
  }
  // And a run that keeps every rule has nothing reported.
  const Command good{"sh", {"-c", "printf '\\211PNG\\r\\n\\032\\n\\0\\0\\0\\0IEND\\256B`\\202' > \"$2/picture.png\"",
                            "sh", "{in}", "{out}"}, png.outputs};
  EXPECT_EQ(run_job({scratch_ / "in" / "input.obj", &good, "/bin/sh", 1}, scratch_ / "run").problem, "");
}
