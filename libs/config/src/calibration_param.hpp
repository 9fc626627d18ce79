#pragma once
// The `cameras[].calibration` row of the camera table (docs/calibration.md). The cameras
// loader reads the file itself (CalibrationFileLoader, calibration_files.hpp): the row
// documents the key, checks that its value is a string, and is written empty, since a written
// configuration carries the numbers the file gave (and a path relative to another folder
// would not resolve from the run folder).
#include "config_table.hpp"

namespace canefollow::config_detail {

Param<CameraConfig> calibration_file_param();

}  // namespace canefollow::config_detail
