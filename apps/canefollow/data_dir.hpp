#pragma once
// Where the program finds its read-only data (scenarios/, tools/, config/): installed under
// PREFIX/share/canefollow beside PREFIX/bin (docs/install.md), or in the source tree it was
// built from.
#include <filesystem>
#include <string_view>

namespace canefollow {

/// The data folder `name` (e.g. "scenarios"): the first folder that exists of
/// 1. <executable's folder>/CANEFOLLOW_DATA_REL/<name>, the installed layout (relative, so an
///    installed tree or an unpacked .deb works wherever it lies);
/// 2. <source tree>/<name>;
/// else <executable's folder>/<name> (for the caller's error message).
std::filesystem::path data_dir(std::string_view name);

/// The folder of the running executable (/proc/self/exe), "." if unknown.
std::filesystem::path executable_dir();

/// The built-in scenarios ($CANEFOLLOW_SCENARIOS when set, else data_dir("scenarios")) and
/// the analysis tools (data_dir("tools")).
std::filesystem::path scenarios_dir();
std::filesystem::path tools_dir();

}  // namespace canefollow
