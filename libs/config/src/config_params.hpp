#pragma once
// The parameter table's sections (config_params*.cpp), in file order.
#include <map>
#include <string>

#include "config_table.hpp"

namespace canefollow::config_detail {

/// The keys of one camera (cameras[].*), relative to the camera.
const Table<CameraConfig>& camera_table();
/// The `cameras` row: a list of maps, each loaded and checked with camera_table().
Param<Config> cameras_param();

/// Append their sections' rows to the root table, in file order.
void add_perception_params(Table<Config>& t);   // tags, detector, attachment, person, region
void add_fusion_params(Table<Config>& t);       // fusion
void add_control_params(Table<Config>& t);      // filter, control, limits
void add_base_safety_params(Table<Config>& t);  // base, safety, health

/// Every key of the configuration, in file order.
const Table<Config>& root_table();
/// A comment for each section of the written file.
const std::map<std::string, std::string>& root_notes();

}  // namespace canefollow::config_detail
