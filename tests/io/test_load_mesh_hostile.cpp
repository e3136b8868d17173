// Hostile inputs to load_mesh and the readers: only regular files are read
// (directories, FIFOs, pipes, devices, sockets and broken links are refused
// with their reason, by load_mesh and by every reader on its own), format
// sniffing keeps every byte for the reader, and the OFF reader's messages
// for byte order marks, CR-only lines, header counts against the file size
// and binary bytes. Loads that could block or read without end run in a
// child under an alarm (support/hostile_input.h).
#include "support/hostile_input.h"

#include <litbake/mesh.h>

#include "base/file_data.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace litbake;
using namespace std::string_literals;
using test::HostileDir;
using test::load_in_child;

namespace {

const std::string kDirectory = "is a directory";
const std::string kFifo = "is a FIFO (named pipe), not a regular file (save its data to a file first)";
const std::string kPipe = "is a pipe, not a regular file (save it to a file first)";
const std::string kZeroLink = "is a character device (/dev/zero), not a regular file";

// One OFF triangle, (0,0,0) (1,0,0) (0,1,0).
const std::string kOffTriangle = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
const std::vector<float> kTrianglePositions{0, 0, 0, 1, 0, 0, 0, 1, 0};
const std::vector<std::uint32_t> kTriangle{0, 1, 2};

using Loader = std::function<Status(const std::string&, Mesh&, Warnings&)>;

// load_mesh and each reader called directly (the readers check on their
// own descriptor too), with the scene reader for the same paths.
std::vector<std::pair<std::string, Loader>> all_loaders() {
  return {
      {"load_mesh", [](const std::string& p, Mesh& m, Warnings& w) { return load_mesh(p, m, w); }},
      {"load_obj", [](const std::string& p, Mesh& m, Warnings& w) { return load_obj(p, m, w); }},
      {"load_ply", [](const std::string& p, Mesh& m, Warnings& w) { return load_ply(p, m, w); }},
      {"load_off", [](const std::string& p, Mesh& m, Warnings& w) { return load_off(p, m, w); }},
      {"load_stl", [](const std::string& p, Mesh& m, Warnings& w) { return load_stl(p, m, w); }},
  };
}

// Every loader on `path`, each in a child under an alarm: it must finish
// and fail with exactly `message`.
void expect_all_refuse(const std::string& path, const std::string& message) {
  for (const auto& [name, load] : all_loaders()) {
    SCOPED_TRACE(name + " " + path);
    const test::ChildLoad r = load_in_child([&, load = load] {
      Mesh m;
      Warnings w;
      return load(path, m, w);
    });
    ASSERT_TRUE(r.finished) << "the load did not finish (signal " << r.signal << ")";
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.message, message);
  }
}

Status load(const std::string& path, Mesh& m, Warnings& w) {
  w.clear();
  return load_mesh(path, m, w);
}

}  // namespace

// ---- only regular files --------------------------------------------------

TEST(LoadMeshHostile, DirectoryIsRefused) {
  HostileDir dir("mesh-dir");
  fs::create_directories(dir / "looks-like.stl");
  fs::create_symlink(dir / "looks-like.stl", dir / "link-to-dir.off");
  expect_all_refuse(dir / "looks-like.stl", kDirectory);
  expect_all_refuse(dir / "link-to-dir.off", kDirectory);
  expect_all_refuse(dir.path().string(), kDirectory);
}

TEST(LoadMeshHostile, FifoIsRefusedWithoutBlocking) {
  HostileDir dir("mesh-fifo");
  for (const char* name : {"f.ply", "f.obj", "f.off", "f.stl", "noext"}) {
    ASSERT_EQ(::mkfifo((dir / name).c_str(), 0600), 0);
    expect_all_refuse(dir / name, kFifo);
  }
  // A link to a FIFO is the FIFO.
  fs::create_symlink(dir / "f.ply", dir / "link.ply");
  expect_all_refuse(dir / "link.ply", kFifo);
}

// bash's <(...) gives /dev/fd/63, an anonymous pipe; sniffing its first
// bytes would lose them for the reader. The writer stays open, so a reader
// that read it would block.
TEST(LoadMeshHostile, AnonymousPipeIsRefused) {
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  ASSERT_EQ(::write(p[1], kOffTriangle.data(), kOffTriangle.size()), ssize_t(kOffTriangle.size()));
  expect_all_refuse("/dev/fd/" + std::to_string(p[0]), kPipe);
  expect_all_refuse("/proc/self/fd/" + std::to_string(p[0]), kPipe);
  ::close(p[0]);
  ::close(p[1]);
}

TEST(LoadMeshHostile, DevicesAreRefused) {
  HostileDir dir("mesh-dev");
  for (const char* name : {"zero.stl", "zero.ply", "zero.obj", "zero.off", "zero"}) {
    fs::create_symlink("/dev/zero", dir / name);
    expect_all_refuse(dir / name, kZeroLink);
  }
  // Through two links.
  fs::create_symlink(dir / "zero.stl", dir / "again.stl");
  expect_all_refuse(dir / "again.stl", kZeroLink);
  // The device itself: no name in parentheses, it is already the path.
  expect_all_refuse("/dev/zero", "is a character device, not a regular file");
  expect_all_refuse("/dev/null", "is a character device, not a regular file");
  fs::create_symlink("/dev/urandom", dir / "random.ply");
  expect_all_refuse(dir / "random.ply", "is a character device (/dev/urandom), not a regular file");
  // A block device, where the machine has one visible.
  for (const char* blk : {"/dev/loop0", "/dev/sda", "/dev/vda", "/dev/nvme0n1"}) {
    struct stat st {};
    if (::stat(blk, &st) == 0 && S_ISBLK(st.st_mode)) {
      fs::create_symlink(blk, dir / "block.off");
      expect_all_refuse(dir / "block.off", std::string("is a block device (") + blk + "), not a regular file");
      break;
    }
  }
}

TEST(LoadMeshHostile, SocketIsRefused) {
  HostileDir dir("mesh-sock");
  const std::string path = dir / "s.off";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  ASSERT_LT(path.size(), sizeof addr.sun_path);
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  expect_all_refuse(path, "is a socket, not a regular file");
  ::close(fd);
}

TEST(LoadMeshHostile, MissingFilesAndBrokenLinks) {
  HostileDir dir("mesh-missing");
  expect_all_refuse(dir / "absent.off", "no such file");
  fs::create_symlink(dir / "absent.off", dir / "dangling.off");
  expect_all_refuse(dir / "dangling.off", "no such file (a symbolic link to a missing file)");
  const std::string file = dir.write("plain.off", kOffTriangle);
  expect_all_refuse(file + "/inside.off", "no such file (a part of the path is not a directory)");
}

// A regular file of size 0 is empty, whatever reading it would give:
// /proc files report st_size 0, and at most st_size bytes are read.
// (load_obj alone reads an empty file as an empty mesh; load_mesh refuses
// it before.)
TEST(LoadMeshHostile, EmptyAndProcFiles) {
  HostileDir dir("mesh-empty");
  for (const auto& [name, loader] : all_loaders()) {
    if (name == "load_obj") continue;
    SCOPED_TRACE(name);
    Mesh m;
    Warnings w;
    for (const char* ext : {"e.off", "e.stl", "e.ply", "e.obj"}) {
      const Status s = loader(dir.write(ext, ""), m, w);
      EXPECT_FALSE(s.ok);
      EXPECT_EQ(s.message, "empty file") << ext;
    }
  }
  Mesh m;
  Warnings w;
  const Status s = load_mesh("/proc/self/status", m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "empty file");
}

// A link to a regular file is that file: read in full.
TEST(LoadMeshHostile, LinkToRegularFileLoads) {
  HostileDir dir("mesh-link");
  dir.write("real.off", kOffTriangle);
  fs::create_symlink("real.off", dir / "link.off");
  fs::create_symlink(dir / "link.off", dir / "link2.off");
  for (const char* name : {"link.off", "link2.off"}) {
    Mesh m;
    Warnings w;
    const Status s = load(dir / name, m, w);
    ASSERT_TRUE(s.ok) << s.message;
    EXPECT_EQ(m.positions, kTrianglePositions);
    EXPECT_EQ(m.triangles, kTriangle);
  }
}

// The shared rule itself (base/file_data.h), on descriptors and paths.
TEST(LoadMeshHostile, RegularFileRuleInFileData) {
  HostileDir dir("mesh-rule");
  EXPECT_TRUE(detail::is_regular_file(dir.write("r.off", "x")));
  EXPECT_FALSE(detail::is_regular_file(dir.path().string()));
  EXPECT_FALSE(detail::is_regular_file("/dev/zero"));
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  EXPECT_EQ(detail::check_regular_file(dir / "fifo").message, kFifo);
  int fd = -1;
  std::size_t size = 0;
  // Opening a FIFO with no writer returns at once (O_NONBLOCK), refused.
  const test::ChildLoad r = load_in_child([&] { return detail::open_regular_file(dir / "fifo", fd, size); });
  ASSERT_TRUE(r.finished);
  EXPECT_EQ(r.message, kFifo);
  const Status ok = detail::open_regular_file(dir / "r.off", fd, size);
  ASSERT_TRUE(ok.ok) << ok.message;
  EXPECT_GE(fd, 0);
  EXPECT_EQ(size, 1u);
  ::close(fd);
  detail::FileData data;
  ASSERT_TRUE(data.open(dir / "r.off").ok);
  EXPECT_EQ(data.view(), "x");
}

// Sniffing a file without a known extension reads its first bytes with
// pread: the reader still gets them all, after a byte order mark too.
TEST(LoadMeshHostile, SniffedFormatsKeepEveryByte) {
  HostileDir dir("mesh-sniff");
  const std::string ascii_stl =
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
      "endsolid t\n";
  for (const auto& [name, bytes] : std::vector<std::pair<std::string, std::string>>{
           {"off-plain", kOffTriangle},
           {"off-bom", "\xEF\xBB\xBF" + kOffTriangle},
           {"stl-plain", ascii_stl},
           {"stl-bom", "\xEF\xBB\xBF" + ascii_stl},
       }) {
    SCOPED_TRACE(name);
    Mesh m;
    Warnings w;
    const Status s = load(dir.write(name, bytes), m, w);
    ASSERT_TRUE(s.ok) << s.message;
    EXPECT_EQ(m.positions, kTrianglePositions);
    EXPECT_EQ(m.triangles, kTriangle);
    EXPECT_TRUE(w.empty()) << w.front().message;
  }
  Mesh m;
  Warnings w;
  EXPECT_EQ(load(dir.write("what", "hello world\n"), m, w).message,
            "unknown mesh format (expected .obj, .ply, .off, .stl, .gltf, .glb or .om)");
}

// ---- OFF messages ----------------------------------------------------------

struct OffCase {
  const char* what;
  std::string bytes;
  std::string error;  // "" if it loads
};

TEST(LoadMeshHostile, OffLineEndsAndByteOrderMarks) {
  HostileDir dir("off-lines");
  const std::vector<std::pair<const char*, std::string>> loads{
      {"byte order mark", "\xEF\xBB\xBF" + kOffTriangle},
      {"CR-only lines", "OFF\r# a comment\r3 1 0\r0 0 0\r1 0 0\r0 1 0\r3 0 1 2\r"},
      {"CR-only, no final CR, counts on the keyword line", "OFF 3 1 0\r0 0 0\r1 0 0\r0 1 0\r3 0 1 2"},
      {"CRLF lines", "OFF\r\n3 1 0\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n"},
      {"byte order mark and CR-only lines", "\xEF\xBB\xBFOFF\r3 1 0\r0 0 0\r1 0 0\r0 1 0\r3 0 1 2\r"},
      {"NUL in a comment", "OFF\n# a\0b\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"s},
  };
  for (const auto& [what, bytes] : loads) {
    SCOPED_TRACE(what);
    Mesh m;
    Warnings w;
    const Status s = load(dir.write("t.off", bytes), m, w);
    ASSERT_TRUE(s.ok) << s.message;
    EXPECT_EQ(m.positions, kTrianglePositions);
    EXPECT_EQ(m.triangles, kTriangle);
    EXPECT_EQ(m.counts.file_faces, 1u);
    EXPECT_TRUE(w.empty()) << w.front().message;
  }
}

TEST(LoadMeshHostile, OffMessages) {
  HostileDir dir("off-msgs");
  const std::vector<OffCase> cases{
      // A lone '\r' inside a file with '\n' lines stays white space (the
      // corpus's assimp/OFF/invalid.off).
      {"lone CR within LF lines", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n2\r20\n",
       "face 1 declares 2 vertices but lists 1"},
      // "6 bytes": the one vertex line "0 0 0\r" after the counts line.
      {"CR-only, counts beyond the file", "OFF\r9 1 0\r0 0 0\r",
       "OFF header claims 9 vertices and 1 faces, but the 6 bytes after it cannot hold them"},
      {"LF, counts beyond the file", "OFF\n100 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
       "OFF header claims 100 vertices and 1 faces, but the 26 bytes after it cannot hold them"},
      {"truncated faces", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "truncated OFF: 1 of 2 faces read"},
      {"NUL in a vertex line", "OFF\n3 1 0\n0 0 0\n1 0\0 0\n0 1 0\n3 0 1 2\n"s,
       "line 4: binary data (byte 0x00) in a text OFF file"},
      {"NUL after the keyword", "OFF\0\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"s,
       "line 1: binary data (byte 0x00) in a text OFF file"},
      {"control byte in a face line", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\x01 2\n",
       "line 6: binary data (byte 0x01) in a text OFF file"},
      {"DEL in a vertex line", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1\x7f 0\n3 0 1 2\n",
       "line 5: binary data (byte 0x7f) in a text OFF file"},
      // NUL bytes where the faces belong: binary data, not "truncated".
      {"NUL padding instead of faces", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n\0\0\0\0\0\0\0\0"s,
       "line 6: binary data (byte 0x00) in a text OFF file"},
      {"CR-only with NUL", "OFF\r2 0 0\r0 0 0\r\0\r"s,
       "line 4: binary data (byte 0x00) in a text OFF file"},
      {"UTF-16LE with byte order mark", "\xFF\xFEO\0F\0F\0\n\0"s,
       "UTF-16 text (it starts with a UTF-16 byte order mark); an OFF file must be ASCII or UTF-8"},
      {"UTF-16BE with byte order mark", "\xFE\xFF\0O\0F\0F\0\n"s,
       "UTF-16 text (it starts with a UTF-16 byte order mark); an OFF file must be ASCII or UTF-8"},
  };
  for (const OffCase& c : cases) {
    SCOPED_TRACE(c.what);
    for (const char* name : {"t.off", "t.dat"}) {  // by extension, and sniffed (all but UTF-16)
      if (std::string(name) == "t.dat" && c.bytes[0] == '\xFF') continue;
      if (std::string(name) == "t.dat" && c.bytes[0] == '\xFE') continue;
      Mesh m;
      Warnings w;
      const Status s = load(dir.write(name, c.bytes), m, w);
      EXPECT_FALSE(s.ok) << name;
      EXPECT_EQ(s.message, c.error) << name;
      EXPECT_EQ(m.vertex_count(), 0u);
    }
  }
}

// NUL padding after the declared faces (a preallocated, partly written file)
// is not part of the mesh: the faces load, with a warning.
TEST(LoadMeshHostile, OffNulPaddingAfterTheFaces) {
  HostileDir dir("off-pad");
  Mesh m;
  Warnings w;
  const Status s = load(dir.write("p.off", kOffTriangle + std::string(64, '\0')), m, w);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(m.positions, kTrianglePositions);
  EXPECT_EQ(m.triangles, kTriangle);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "binary data after the 1 declared faces (from line 7) was ignored");
}

// ---- the command line --------------------------------------------------------

class HostileCli : public ::testing::Test {
 protected:
  HostileDir dir{"mesh-cli"};
  std::string out() const { return dir / "out/lit.ply"; }
  std::string err() const { return dir / "err"; }
  void SetUp() override { fs::create_directories(dir / "out"); }
  void expect_no_output() const { EXPECT_TRUE(test::listing(dir / "out").empty()); }
};

TEST_F(HostileCli, BakeRefusesFifoDeviceDirectoryAndPipe) {
  ASSERT_EQ(::mkfifo((dir / "in.off").c_str(), 0600), 0);
  test::ChildResult r = test::run_cli({"bake", dir / "in.off", "-o", out(), "-q"}, err());
  test::expect_cli_error(r, dir / "in.off", kFifo);
  expect_no_output();

  fs::create_symlink("/dev/zero", dir / "zero.stl");
  r = test::run_cli({"bake", dir / "zero.stl", "-o", out(), "-q"}, err());
  test::expect_cli_error(r, dir / "zero.stl", kZeroLink);
  expect_no_output();

  fs::create_directories(dir / "mesh.ply");
  r = test::run_cli({"bake", dir / "mesh.ply", "-o", out(), "-q"}, err());
  test::expect_cli_error(r, dir / "mesh.ply", kDirectory);
  expect_no_output();

  // `litbake bake /dev/stdin` with stdin a pipe whose writer stays open: a
  // reader that read it would block until the alarm.
  r = test::run_cli({"bake", "/dev/stdin", "-o", out(), "-q"}, err(), [] {
    int p[2];
    if (::pipe(p) != 0) ::_exit(125);
    if (::write(p[1], kOffTriangle.data(), kOffTriangle.size()) < 0) ::_exit(125);
    ::dup2(p[0], 0);
  });
  test::expect_cli_error(r, "/dev/stdin", kPipe);
  expect_no_output();
}

TEST_F(HostileCli, InfoRefusesFifoAndDevice) {
  ASSERT_EQ(::mkfifo((dir / "in.stl").c_str(), 0600), 0);
  test::ChildResult r = test::run_cli({"info", dir / "in.stl"}, err());
  test::expect_cli_error(r, dir / "in.stl", kFifo);
  fs::create_symlink("/dev/zero", dir / "zero.obj");
  r = test::run_cli({"info", dir / "zero.obj"}, err());
  test::expect_cli_error(r, dir / "zero.obj", kZeroLink);
}

TEST_F(HostileCli, UnreadableFile) {
  const std::string in = dir.write("locked.off", kOffTriangle);
  fs::permissions(in, fs::perms::none);
  fs::permissions(dir.path(), fs::perms::all);
  fs::permissions(dir / "out", fs::perms::all);
  const test::ChildResult r = test::run_cli({"bake", in, "-o", out(), "-q"}, err(), [] {
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(126);
    if (::access(LITBAKE_CLI, X_OK) != 0) ::_exit(125);  // the build folder is private to root
  });
  if (r.exit_code == 126) GTEST_SKIP() << "cannot drop privileges here";
  if (r.exit_code == 125) GTEST_SKIP() << "the program is not reachable by the unprivileged user (private build folder)";
  test::expect_cli_error(r, in, "cannot open file: Permission denied");
  expect_no_output();
}

// ---- the regression inputs -----------------------------------------------------

TEST(LoadMeshHostile, OffRegressionFiles) {
  Mesh m;
  Warnings w;
  Status s = load(test::project_path("tests/regressions/off-cr-only-lines.off"), m, w);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(m.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}));
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 1, 2, 1, 3, 2}));
  s = load(test::project_path("tests/regressions/off-nul-in-vertex-line.off"), m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "line 6: binary data (byte 0x00) in a text OFF file");
}
