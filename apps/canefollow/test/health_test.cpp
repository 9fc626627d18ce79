// Camera health in the closed loop (fusion/camera_health.hpp; docs/configuration.md, "Camera
// health"): `canefollow sim` on short walks the test writes (6 m at 1.0 m/s after 0.5 s
// standing), run as the program with the default configuration. The camera that sees the
// user (cam0, 30 deg to forward: the user walks at a bearing of about 52 deg, spec/system.md
// section 2) fails as a dead USB camera would, delivering no frames. Expected times come from
// the defaults: health.frame_timeout_s 0.5 s, safety.reacquire_s 0.5 s.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "e2e_util.hpp"

namespace canefollow::e2e {
namespace {

namespace fs = std::filesystem;

constexpr double kTickS = 1.0 / 120.0;

struct SimRun {
  RunResult run;
  Json summary;
};

/// A 6 m walk with the given events (YAML list items), run by `canefollow sim`.
SimRun walk(const std::string& name, const std::string& events) {
  const fs::path dir = fresh_dir("health_" + name);
  write_text(dir / "walk.yaml", "name: " + name +
                                    "\n"
                                    "path:\n"
                                    "  - {name: straight, type: line, length_m: 6.0}\n"
                                    "speed: {mode: constant, value_mps: 1.0}\n"
                                    "start_delay_s: 0.5\n" +
                                    (events.empty() ? std::string() : "events:\n" + events));
  SimRun r;
  r.run = run_canefollow("sim --scenario walk.yaml --out out --no-figures", dir);
  r.summary = Json::parse(read_text(dir / "out" / "summary.json"));
  return r;
}

/// The health events of a summary as text, for failure messages.
std::string health_text(const Json& s) {
  std::string out;
  for (const Json& e : s["health"]["events"].items) out += "  " + e["message"].text + "\n";
  return out;
}

// The defect: cam0 dead from t = 0 for the whole trial. The robot never sees the user and
// never moves; that must be said: a health event for cam0 at the frame timeout (in
// summary.json, kept apart from the safety events, and on stderr), "never_acquired", and one
// plain line instead of a table of errors in metres (which would be the user's distance
// from a robot that never followed). The run itself worked: exit status 0.
TEST(CameraHealthTrial, DeadSeeingCameraIsReportedAndTheUserNeverAcquired) {
  const SimRun r =
      walk("cam0-dead", "  - {type: camera_fail, t_s: 0, duration_s: 600, camera: 0}\n");
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  const Json& s = r.summary;
  EXPECT_FALSE(s["acquired"].boolean);
  EXPECT_TRUE(s["never_acquired"].boolean);
  EXPECT_EQ(s["time_to_acquire_s"].type, Json::Type::kNull);

  // Exactly one health event: cam0 without frames, raised one frame timeout after the start.
  const Json& events = s["health"]["events"];
  ASSERT_EQ(events.items.size(), 1u) << health_text(s);
  const Json& e = events.items[0];
  EXPECT_EQ(e["camera"].number, 0);
  EXPECT_EQ(e["kind"].text, "no_frames");
  EXPECT_FALSE(e["recovered"].boolean);
  EXPECT_NEAR(e["t_s"].number, 0.5, kTickS + 1e-6);
  EXPECT_EQ(e["message"].text, "camera 0 (cam0): no frame for 0.50 s");
  // Per camera counts: cam0 gave nothing, the others about a frame a tick (120 Hz) and no
  // tags (the far side, and cam1, whose view the user's legs barely enter without cam0).
  const Json& cams = s["health"]["cameras"];
  ASSERT_EQ(cams.items.size(), 4u);
  EXPECT_EQ(cams.items[0]["frames"].number, 0);
  EXPECT_FALSE(cams.items[0]["healthy"].boolean);
  const double ticks = s["detection"]["frames"].number;
  for (std::size_t i = 1; i < 4; ++i) {
    EXPECT_GT(cams.items[i]["frames"].number, 0.95 * ticks) << "camera " << i;
    EXPECT_TRUE(cams.items[i]["healthy"].boolean) << "camera " << i;
  }
  // Kept apart: the safety events say nothing of cameras.
  for (const Json& se : s["safety"]["events"].items)
    EXPECT_EQ(se["cause"].text.find("camera"), std::string::npos) << se["cause"].text;

  EXPECT_NE(r.run.out.find("NEVER ACQUIRED"), std::string::npos) << r.run.out;
  EXPECT_EQ(r.run.out.find("error (mean abs)"), std::string::npos) << r.run.out;
  EXPECT_EQ(r.run.out.find("tracking (true body)"), std::string::npos) << r.run.out;
  EXPECT_NE(r.run.out.find("camera 0 (cam0): no frame for 0.50 s"), std::string::npos);
  EXPECT_NE(r.run.err.find("health: camera 0 (cam0): no frame for 0.50 s"), std::string::npos)
      << r.run.err;
}

// The same walk with every camera working: acquired (the legs seen steadily for
// reacquire_s from about the first tick, so following by about 0.5-1 s), no health event,
// the error table printed. The control of the case above: what it reports is the fault's.
TEST(CameraHealthTrial, HealthyWalkIsAcquiredWithoutHealthEvents) {
  const SimRun r = walk("healthy", "");
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  const Json& s = r.summary;
  EXPECT_TRUE(s["acquired"].boolean);
  EXPECT_FALSE(s["never_acquired"].boolean);
  EXPECT_GE(s["time_to_acquire_s"].number, 0.5);
  EXPECT_LE(s["time_to_acquire_s"].number, 1.5);
  EXPECT_TRUE(s["health"]["events"].items.empty()) << health_text(s);
  for (const Json& c : s["health"]["cameras"].items) EXPECT_TRUE(c["healthy"].boolean);
  // cam0 sees the legs; cam2 and cam3, on the far side, never have them in view.
  EXPECT_GT(s["health"]["cameras"].items[0]["detections"].number, 0);
  EXPECT_GT(s["health"]["cameras"].items[0]["ticks_leg_in_view"].number, 0);
  EXPECT_EQ(s["health"]["cameras"].items[2]["ticks_leg_in_view"].number, 0);
  EXPECT_EQ(s["health"]["cameras"].items[3]["ticks_leg_in_view"].number, 0);
  EXPECT_NE(r.run.out.find("error (mean abs)"), std::string::npos) << r.run.out;
  EXPECT_EQ(r.run.out.find("NEVER ACQUIRED"), std::string::npos) << r.run.out;
}

// cam0 fails for 2 s mid-walk (from t = 3 s): raised at 3.5 s, recovered at 5 s with the
// outage's length (2 s, to within a frame period and the camera's phase).
TEST(CameraHealthTrial, CameraFailingMidWalkRaisesAndRecovers) {
  const SimRun r =
      walk("cam0-2s", "  - {type: camera_fail, t_s: 3.0, duration_s: 2.0, camera: 0}\n");
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  const Json& s = r.summary;
  EXPECT_TRUE(s["acquired"].boolean);
  int raised = 0, recovered = 0;
  for (const Json& e : s["health"]["events"].items) {
    if (e["camera"].number != 0 || e["kind"].text != "no_frames") continue;
    if (e["recovered"].boolean) {
      ++recovered;
      EXPECT_NEAR(e["t_s"].number, 5.0, 0.05);
      EXPECT_NEAR(e["duration_s"].number, 2.0, 0.05);
    } else {
      ++raised;
      EXPECT_NEAR(e["t_s"].number, 3.5, 0.05);
    }
  }
  EXPECT_EQ(raised, 1) << health_text(s);
  EXPECT_EQ(recovered, 1) << health_text(s);
  EXPECT_TRUE(s["health"]["cameras"].items[0]["healthy"].boolean);
}

}  // namespace
}  // namespace canefollow::e2e
