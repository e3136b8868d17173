// Shared helpers for the test programs.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace litbake::test {

// ../shared/meshes beside the project, or "" when it is absent.
inline std::string shared_meshes() {
  std::filesystem::path p(LITBAKE_SHARED_MESHES);
  return std::filesystem::is_directory(p) ? p.lexically_normal().string() : std::string();
}

inline std::string project_path(const std::string& rel) {
  return (std::filesystem::path(LITBAKE_SOURCE_DIR) / rel).string();
}

// Path of a shared mesh; the calling test must GTEST_SKIP when it is empty.
inline std::string shared_mesh(const std::string& rel) {
  const std::string root = shared_meshes();
  if (root.empty()) return {};
  return (std::filesystem::path(root) / rel).string();
}

}  // namespace litbake::test

#define LITBAKE_REQUIRE_SHARED(var, rel)                                             \
  const std::string var = ::litbake::test::shared_mesh(rel);                         \
  if (var.empty()) GTEST_SKIP() << "../shared/meshes is absent: skipping (" rel ")"; \
  else if (!std::filesystem::exists(var)) GTEST_SKIP() << "missing shared mesh " rel
