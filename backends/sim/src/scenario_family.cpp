#include "canefollow/sim/scenario_family.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "scenario_family_internal.hpp"

namespace canefollow::sim {

namespace {

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// One parameter of a family: a number in [lo, hi] or one of `choices`.
struct Param {
  std::string key;
  std::string meaning;
  double lo = 0.0, hi = 0.0;
  std::string fallback;              // the default, as written
  std::vector<std::string> choices;  // non-empty: a choice
};

struct Family {
  FamilyInfo info;
  std::vector<Param> params;
};

using family_detail::kDirs2;
using family_detail::kDirs4;

const std::vector<Family>& families() {
  static const std::vector<Family> f = [] {
    auto angle = [](const char* fb) { return Param{"a", "turn angle, deg", 10, 180, fb, {}}; };
    auto radius = [](const char* fb) { return Param{"r", "radius, m", 0.5, 20, fb, {}}; };
    auto lurch = [](const char* fb) {
      return Param{"lurch", "pelvis lurch, m", 0.01, 0.5, fb, {}};
    };
    auto gap = [](const char* fb) { return Param{"gap", "to the stop, s", 0.0, 10, fb, {}}; };
    const Param dir4{"dir", "lurch direction", 0, 0, "forward", kDirs4};
    const Param dir2{"dir", "turn direction", 0, 0, "toward", kDirs2};
    std::vector<Family> v;
    v.push_back(
        {{"s-bend", "r=1.5", "5 m, arcs +90, -180, +90 deg of radius r, 5 m"}, {radius("1.5")}});
    v.push_back({{"turn", "dir=toward a=90 r=0.75",
                  "6 m, one arc of a deg and radius r toward or away from the robot, 6 m"},
                 {dir2, angle("90"), radius("0.75")}});
    v.push_back({{"stumble", "dir=forward lurch=0.15",
                  "16 m straight; a stumble at 5 m: the pelvis lurches `lurch` m forward, "
                  "backward, toward or away from the robot"},
                 {dir4, lurch("0.15")}});
    v.push_back({{"stumble-stop", "dir=forward lurch=0.15 gap=0.5",
                  "20 m straight; a stumble at 5 m, a 3 s stop `gap` s later, then on"},
                 {dir4, lurch("0.15"), gap("0.5")}});
    v.push_back({{"turn-stop", "dir=toward a=90 gap=0.5 r=0.75",
                  "6 m, an arc of a deg and radius r, 8 m; a 3 s stop `gap` s after the arc"},
                 {dir2, angle("90"), gap("0.5"), radius("0.75")}});
    v.push_back(
        {{"speed", "v=1.0", "24 m straight at a constant v m/s, 2.5 s stops at 8 m and 16 m"},
         {Param{"v", "walking speed, m/s", 0.2, 2.5, "1.0", {}}}});
    v.push_back({{"left-side", "r=1.5 lurch=0.1",
                  "the robot on the user's left (config mirrored): 6 m, the s-bend of radius "
                  "r, 10 m; a toward-stumble at 3 m, a 3 s stop 3 m into the exit"},
                 {radius("1.5"), lurch("0.1")}});
    v.push_back(
        {{"cameras", "layout=three r=1.5",
          "another camera layout (three: 3 cameras at 0, +60, -60 deg; high: the "
          "cameras at 0.50 m pitched down) on left-side's walk, robot on the right, "
          "lurch 0.1 m"},
         {Param{"layout", "camera layout", 0, 0, "three", {"three", "high"}}, radius("1.5")}});
    return v;
  }();
  return f;
}

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw ScenarioError("scenario '" + name + "': " + what);
}

PathSegment line(const char* name, double length_m) {
  PathSegment s;
  s.name = name;
  s.type = PathSegment::Type::kLine;
  s.length_m = length_m;
  return s;
}

PathSegment arc(const char* name, double radius_m, double angle_deg) {
  PathSegment s;
  s.name = name;
  s.type = PathSegment::Type::kArc;
  s.radius_m = radius_m;
  s.angle_rad = deg_to_rad(angle_deg);
  s.length_m = radius_m * std::abs(s.angle_rad);
  return s;
}

// Lurch for a robot on the user's right: toward the robot is the user's right (-y).
Vec2 lurch_vector(const std::string& dir, double lurch_m) {
  if (dir == "forward") return Vec2(lurch_m, 0.0);
  if (dir == "backward") return Vec2(-lurch_m, 0.0);
  if (dir == "toward") return Vec2(0.0, -lurch_m);
  return Vec2(0.0, lurch_m);  // away
}

// A turn toward the robot on the user's right is a right (clockwise, negative) turn.
double turn_sign(const std::string& dir) {
  return dir == "toward" ? -1.0 : 1.0;
}

void add_anchored(Scenario& sc, EventType type, double path_m, double after_s, double duration_s,
                  const Vec2& lurch_m = Vec2::Zero()) {
  Event e;
  e.type = type;
  e.duration_s = duration_s;
  e.lurch_m = lurch_m;
  // Provisional time for the subject's nominal 1 m/s; fit_family_to_trial() retimes it.
  e.t_s = sc.start_delay_s + kGaitStartLagS + path_m + after_s;
  sc.family.anchors.push_back({sc.events.size(), path_m, after_s});
  sc.events.push_back(e);
}

constexpr double kStumbleS = 1.2;  // scenario_parse.cpp: lurch 0.25 s, recovery about 1 s
constexpr double kStopS = 3.0;

// The s-bend: arcs of +90, -180, +90 deg (away, toward, away for a robot on the right).
void add_s_bend(std::vector<PathSegment>& segs, double r) {
  segs.push_back(arc("bend1", r, 90.0));
  segs.push_back(arc("bend2", r, -180.0));
  segs.push_back(arc("bend3", r, 90.0));
}

// left-side's and cameras' walk: 6 m, the s-bend, 10 m; a toward-stumble at 3 m, a stop 3 m
// into the exit.
void composite_walk(Scenario& sc, double r, double lurch_m) {
  sc.segments.push_back(line("approach", 6.0));
  add_s_bend(sc.segments, r);
  sc.segments.push_back(line("exit", 10.0));
  add_anchored(sc, EventType::kStumble, 3.0, 0.0, kStumbleS, lurch_vector("toward", lurch_m));
  add_anchored(sc, EventType::kStop, 6.0 + 2.0 * kPi * r + 3.0, 0.0, kStopS);
}

}  // namespace

namespace family_detail {

std::string family_list() {
  std::string list;
  for (const Family& f : families()) list += (list.empty() ? "" : ", ") + f.info.name;
  return list;
}

}  // namespace family_detail

using family_detail::family_list;

const std::vector<FamilyInfo>& scenario_families() {
  static const std::vector<FamilyInfo> infos = [] {
    std::vector<FamilyInfo> v;
    for (const Family& f : families()) v.push_back(f.info);
    return v;
  }();
  return infos;
}

bool is_family_name(const std::string& name) {
  return name.rfind(kFamilyPrefix, 0) == 0;
}

std::string family_of(const std::string& scenario_name) {
  if (!is_family_name(scenario_name)) return "";
  const std::string rest = scenario_name.substr(std::string(kFamilyPrefix).size());
  return rest.substr(0, rest.find_first_of(":,"));
}

Scenario family_scenario(const std::string& name) {
  if (!is_family_name(name)) fail(name, "not a family scenario (family:<family>[:key=value...])");
  // Split "family:<family>:k=v:k=v" (',' also separates).
  std::vector<std::string> parts;
  {
    std::string cur;
    for (char c : name.substr(std::string(kFamilyPrefix).size())) {
      if (c == ':' || c == ',') {
        parts.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    parts.push_back(cur);
  }
  const std::string fam_name = parts.front();
  const auto fit = std::find_if(families().begin(), families().end(),
                                [&](const Family& f) { return f.info.name == fam_name; });
  if (fit == families().end())
    fail(name, "family '" + fam_name + "' is not a family; allowed: " + family_list());
  const Family& fam = *fit;
  std::string keys;
  for (const Param& p : fam.params) keys += (keys.empty() ? "" : ", ") + p.key;

  std::map<std::string, std::string> given;
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::string& kv = parts[i];
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      fail(name, "parameter '" + kv + "' is not key=value; keys of " + fam_name + ": " + keys);
    const std::string key = kv.substr(0, eq);
    if (std::none_of(fam.params.begin(), fam.params.end(),
                     [&](const Param& p) { return p.key == key; }))
      fail(name, "'" + key + "' is not a parameter of " + fam_name + "; allowed: " + keys);
    if (given.count(key) != 0) fail(name, "parameter '" + key + "' given twice");
    given[key] = kv.substr(eq + 1);
  }
  std::map<std::string, double> number;
  std::map<std::string, std::string> choice;
  std::string canonical = std::string(kFamilyPrefix) + fam_name;
  for (const Param& p : fam.params) {
    const std::string text = given.count(p.key) != 0 ? given[p.key] : p.fallback;
    if (!p.choices.empty()) {
      if (std::find(p.choices.begin(), p.choices.end(), text) == p.choices.end()) {
        std::string list;
        for (const auto& c : p.choices) list += (list.empty() ? "" : ", ") + c;
        fail(name, p.key + " = '" + text + "' is not allowed; allowed: " + list);
      }
      choice[p.key] = text;
      canonical += ":" + p.key + "=" + text;
    } else {
      std::size_t used = 0;
      double v = std::nan("");
      try {
        v = std::stod(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != text.size() || text.empty() || !(v >= p.lo && v <= p.hi))
        fail(name, p.key + " = '" + text + "' (" + p.meaning + ") is not allowed; allowed: [" +
                       num(p.lo) + ", " + num(p.hi) + "]");
      number[p.key] = v;
      canonical += ":" + p.key + "=" + num(v);
    }
  }

  Scenario sc;
  sc.name = canonical;
  sc.source_file = canonical;
  sc.description = fam.info.summary;
  sc.kind = ScenarioKind::kWalk;
  sc.start_delay_s = 2.0;
  sc.end_hold_s = 2.0;
  sc.speed.mode = SpeedProfile::Mode::kSubject;
  sc.speed.trial = "path1";
  sc.family.is_family = true;
  sc.family.lateral_for_side_right = true;

  if (fam_name == "s-bend") {
    sc.segments.push_back(line("approach", 5.0));
    add_s_bend(sc.segments, number["r"]);
    sc.segments.push_back(line("exit", 5.0));
  } else if (fam_name == "turn") {
    sc.segments.push_back(line("approach", 6.0));
    sc.segments.push_back(arc("turn", number["r"], turn_sign(choice["dir"]) * number["a"]));
    sc.segments.push_back(line("exit", 6.0));
  } else if (fam_name == "stumble") {
    sc.segments.push_back(line("straight", 16.0));
    add_anchored(sc, EventType::kStumble, 5.0, 0.0, kStumbleS,
                 lurch_vector(choice["dir"], number["lurch"]));
  } else if (fam_name == "stumble-stop") {
    sc.segments.push_back(line("straight", 20.0));
    add_anchored(sc, EventType::kStumble, 5.0, 0.0, kStumbleS,
                 lurch_vector(choice["dir"], number["lurch"]));
    add_anchored(sc, EventType::kStop, 5.0, number["gap"], kStopS);
  } else if (fam_name == "turn-stop") {
    const double r = number["r"];
    const double a = number["a"];
    sc.segments.push_back(line("approach", 6.0));
    sc.segments.push_back(arc("turn", r, turn_sign(choice["dir"]) * a));
    sc.segments.push_back(line("exit", 8.0));
    add_anchored(sc, EventType::kStop, 6.0 + r * deg_to_rad(a), number["gap"], kStopS);
  } else if (fam_name == "speed") {
    sc.speed.mode = SpeedProfile::Mode::kConstant;
    sc.speed.constant_mps = number["v"];
    sc.segments.push_back(line("straight", 24.0));
    add_anchored(sc, EventType::kStop, 8.0, 0.0, 2.5);
    add_anchored(sc, EventType::kStop, 16.0, 0.0, 2.5);
  } else if (fam_name == "left-side") {
    sc.family.force_side_left = true;
    composite_walk(sc, number["r"], number["lurch"]);
  } else {  // cameras
    sc.family.camera_layout = choice["layout"];
    composite_walk(sc, number["r"], 0.1);
  }
  return sc;
}

}  // namespace canefollow::sim
