#include "data_dir.hpp"

#include <cstdlib>
#include <system_error>

// Both set by apps/canefollow/CMakeLists.txt: the source tree, and the data folder relative to
// the installed executable's folder (CMAKE_INSTALL_BINDIR to CMAKE_INSTALL_DATADIR/canefollow).
#ifndef CANEFOLLOW_SOURCE_DIR
#define CANEFOLLOW_SOURCE_DIR "."
#endif
#ifndef CANEFOLLOW_DATA_REL
#define CANEFOLLOW_DATA_REL "../share/canefollow"
#endif

namespace canefollow {

std::filesystem::path executable_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path(".") : exe.parent_path();
}

std::filesystem::path data_dir(std::string_view name) {
  const std::filesystem::path exe = executable_dir();
  // The installed layout first: a binary built from a source tree that still exists must use
  // the data installed with it, not the (maybe newer) tree's.
  const std::filesystem::path installed = (exe / CANEFOLLOW_DATA_REL / name).lexically_normal();
  std::error_code ec;
  if (std::filesystem::is_directory(installed, ec)) return installed;
  const std::filesystem::path src = std::filesystem::path(CANEFOLLOW_SOURCE_DIR) / name;
  if (std::filesystem::is_directory(src, ec)) return src;
  return exe / name;
}

std::filesystem::path scenarios_dir() {
  if (const char* env = std::getenv("CANEFOLLOW_SCENARIOS"); env != nullptr) return env;
  return data_dir("scenarios");
}

std::filesystem::path tools_dir() {
  return data_dir("tools");
}

}  // namespace canefollow
