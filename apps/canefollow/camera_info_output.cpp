// camera_info/cam<i>.yaml of a run folder (camera_info_output.hpp).
#include "camera_info_output.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "canefollow/config/calibration_files.hpp"

namespace canefollow {

void write_camera_infos(const TrialWriter& writer, const Config& cfg) {
  const auto dir = writer.dir() / "camera_info";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create {}: {}", dir.string(), ec.message()));
  for (std::size_t i = 0; i < cfg.cameras.size(); ++i) {
    writer.write_text(fmt::format("camera_info/cam{}.yaml", i), camera_info_yaml(cfg.cameras[i]));
  }
}

}  // namespace canefollow
