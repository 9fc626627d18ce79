// The `cameras[].calibration` row (calibration_param.hpp).
#include "calibration_param.hpp"

#include <string>

#include "config_codec.hpp"

namespace canefollow::config_detail {

Param<CameraConfig> calibration_file_param() {
  Param<CameraConfig> p;
  p.key = "calibration";
  p.type = Codec<std::string>::type();
  p.range = "ROS camera_info or Kalibr camchain YAML: FILE or FILE#camN";
  p.description =
      "file (relative to the config's folder) giving width to distortion, and a Kalibr camN's "
      "mount; optional, written empty (docs/calibration.md)";
  p.optional = true;
  p.load = [](CameraConfig&, const YAML::Node& n, const std::string& path) {
    (void)Codec<std::string>::decode(n, path);  // read by the cameras loader
  };
  p.emit = [](YAML::Emitter& out, const CameraConfig&) {
    Codec<std::string>::encode(out, std::string());
  };
  p.text = [](const CameraConfig&) { return Codec<std::string>::text(std::string()); };
  p.check = [](const CameraConfig&, const std::string&) {};
  return p;
}

}  // namespace canefollow::config_detail
