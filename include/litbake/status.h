// litbake/status.h: how the library reports failure.
//
// The library never prints and never exits. A function that can fail returns a
// Status (or fills one); the message names the problem in one line and does not
// repeat the file name (the caller, e.g. the CLI, prefixes "<file>: "). Status
// is [[nodiscard]]: the compiler warns where a returned one is ignored.
// Warnings (recoverable oddities such as a missing MTL file) are collected
// apart from errors, as tinyobjloader's ObjReader::Warning() / Error() do.
// A warning about a file other than the one the call was given (an OBJ's
// MTL library) names that file in `file`; the caller prefixes the rest with
// its own input's name, as it does for errors.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// `text` as a one-line message shows it: every control character (a byte
// below 0x20, DEL, and the C1 controls U+0080 to U+009F in UTF-8) as an
// escape (\n, \r, \t, else \xNN, and \u0080 to \u009f), so that a file
// named "bad\nname.ply", or an MTL name holding a terminal's escape
// sequence, can neither break the line nor drive the terminal; every other
// byte (UTF-8 text) is kept. The CLI prints every error, warning and
// summary through it, and Python's litbake.Error holds its result.
inline std::string escape_controls(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string r;
  r.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == 0xc2 && i + 1 < text.size() && (static_cast<unsigned char>(text[i + 1]) & 0xe0) == 0x80) {
      const auto d = static_cast<unsigned char>(text[++i]);
      r += "\\u00";
      r += kHex[d >> 4];
      r += kHex[d & 15];
    } else if (c >= 0x20 && c != 0x7f) {
      r += char(c);
    } else if (c == '\n' || c == '\r' || c == '\t') {
      r += c == '\n' ? "\\n" : c == '\r' ? "\\r" : "\\t";
    } else {
      r += "\\x";
      r += kHex[c >> 4];
      r += kHex[c & 15];
    }
  }
  return r;
}

struct [[nodiscard]] Status {
  bool ok = true;
  std::string message;  // empty when ok

  static Status success() { return {}; }
  // The message as escape_controls shows it: one line, whatever the input
  // held (a key or a name quoted from a file may hold any byte).
  static Status error(std::string_view msg) { return Status{false, escape_controls(msg)}; }
  explicit operator bool() const { return ok; }
};

struct Warning {
  std::string file;     // the file it is about; empty: the caller's input
  std::string message;  // one line, without the file name

  // The message is kept as escape_controls shows it, as a Status's is.
  Warning(std::string_view msg) : message(escape_controls(msg)) {}  // NOLINT: a plain text is about the input
  Warning(std::string about, std::string_view msg) : file(std::move(about)), message(escape_controls(msg)) {}
  Warning(const std::string& msg) : Warning(std::string_view(msg)) {}  // NOLINT
  Warning(const char* msg) : Warning(std::string_view(msg)) {}  // NOLINT
  bool operator==(const Warning& o) const { return file == o.file && message == o.message; }
};

// "<file>: <message>" for a warning about another file, else the message:
// the form --stats, compare's report and Python's lists hold.
inline std::string warning_text(const Warning& w) { return w.file.empty() ? w.message : w.file + ": " + w.message; }

using Warnings = std::vector<Warning>;

#pragma GCC visibility pop
}  // namespace litbake
