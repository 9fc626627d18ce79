#pragma once
// The cameras' calibration in a run folder (docs/calibration.md): camera_info/cam<i>.yaml, the
// ROS camera_info of each camera of the configuration the run used.
#include "canefollow/config/config.hpp"
#include "trial_output.hpp"

namespace canefollow {

/// Writes camera_info/cam<i>.yaml into the writer's folder for every camera of `cfg` (the
/// robot's belief in a simulated trial, not the simulated world's truth). Throws
/// std::runtime_error naming the file when it cannot.
void write_camera_infos(const TrialWriter& writer, const Config& cfg);

}  // namespace canefollow
