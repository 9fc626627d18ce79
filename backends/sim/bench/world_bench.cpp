// Speed of the world alone in geometric mode: a paper-path trial (P1, asphalt, seed 1)
// with the world stepped at 500 Hz and the cameras read at 120 Hz, the robot held at the
// target by a ground-truth follower. Prints the CPU time and what the cameras saw.
//
//   sim_world_bench [scenario] [subject] [ground]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <string>

#include "../test/follower.hpp"
#include "canefollow/sim/world.hpp"

using namespace canefollow;
using namespace canefollow::sim;

int main(int argc, char** argv) {
  const std::string scenario = argc > 1 ? argv[1] : "paper-path";
  const std::string subject = argc > 2 ? argv[2] : "P1";
  const Ground ground = parse_ground(argc > 3 ? argv[3] : "asphalt");
  const Config cfg = default_config();
  const Scenario sc = load_scenario(scenario, std::string(CANEFOLLOW_SOURCE_DIR) + "/scenarios");
  const std::clock_t c0 = std::clock();
  SimWorld w(cfg, sc, subject_by_name(subject), ground, 1);
  std::vector<CameraFrame> frames;
  long ticks = 0;
  long frames_total = 0;
  long dets_total = 0;
  long left_ticks = 0;
  long right_ticks = 0;
  double pf_err_sum = 0.0;
  double pf_dx_sum = 0.0;
  double pf_dy_sum = 0.0;
  double pf_dx_sq = 0.0;
  double pf_dy_sq = 0.0;
  double pf_dth_sq = 0.0;
  const double dt = 0.002;
  double next_tick = 1.0 / cfg.rate_hz;
  while (!w.done()) {
    w.step(dt, testing::truth_follower(w, cfg));
    if (w.time_s() + 1e-12 < next_tick) continue;
    next_tick += 1.0 / cfg.rate_hz;
    w.read_cameras(w.time_s(), frames);
    ++ticks;
    bool l = false;
    bool r = false;
    for (const CameraFrame& f : frames) {
      ++frames_total;
      for (const TagDetection& d : f.detections) {
        ++dets_total;
        l |= d.tag_id == 0 || d.tag_id == 1;
        r |= d.tag_id == 2 || d.tag_id == 3;
      }
    }
    left_ticks += l;
    right_ticks += r;
    const WorldTruth& t = w.truth();
    const double dx = t.body_pointfoot.x - t.body_pelvis.x;
    const double dy = t.body_pointfoot.y - t.body_pelvis.y;
    const double dth = wrap_angle(t.body_pointfoot.theta - t.body_pelvis.theta);
    pf_err_sum += std::hypot(dx, dy);
    pf_dx_sum += dx;
    pf_dy_sum += dy;
    pf_dx_sq += dx * dx;
    pf_dy_sq += dy * dy;
    pf_dth_sq += dth * dth;
  }
  const double cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf("scenario %s subject %s ground %s: simulated %.1f s, distance %.2f m\n",
              scenario.c_str(), subject.c_str(), ground_name(ground), w.time_s(),
              w.truth().distance_m);
  std::printf("cpu %.3f s (%.0fx real time), %.2f us per 500 Hz step incl. camera reads\n", cpu_s,
              w.time_s() / cpu_s, 1e6 * cpu_s / (w.time_s() / dt));
  std::printf("ticks %ld, frames %ld (%.2f per tick), detections %ld (%.2f per frame)\n", ticks,
              frames_total, static_cast<double>(frames_total) / static_cast<double>(ticks),
              dets_total, static_cast<double>(dets_total) / static_cast<double>(frames_total));
  std::printf("ticks with a left-leg detection %.3f, right-leg %.3f\n",
              static_cast<double>(left_ticks) / static_cast<double>(ticks),
              static_cast<double>(right_ticks) / static_cast<double>(ticks));
  const double n = static_cast<double>(ticks);
  std::printf(
      "point-foot - pelvis (body frame): mean |d| %.1f mm; x mean %.1f rms %.1f mm; y mean %.1f "
      "rms %.1f mm; theta rms %.2f deg\n",
      1e3 * pf_err_sum / n, 1e3 * pf_dx_sum / n, 1e3 * std::sqrt(pf_dx_sq / n), 1e3 * pf_dy_sum / n,
      1e3 * std::sqrt(pf_dy_sq / n), rad_to_deg(std::sqrt(pf_dth_sq / n)));
  return 0;
}
