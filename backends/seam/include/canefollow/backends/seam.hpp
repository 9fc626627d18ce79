#pragma once
// The one seam between the following loop and the world (spec/simulation.md, "One loop, two
// backends"): camera sources and the base. The real robot (V4L2 cameras, serial
// microcontroller) and the simulator (renderer or geometric cameras, simulated base running
// the firmware core) implement the same interfaces; the loop sees nothing else. The two
// halves are apart: base_backend.hpp (no OpenCV) and camera_source.hpp.
#include "canefollow/backends/base_backend.hpp"
#include "canefollow/backends/camera_source.hpp"
