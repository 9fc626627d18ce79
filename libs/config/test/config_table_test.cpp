// The parameter table's machinery (src/config_table.hpp, config_rules.hpp, config_codec.hpp)
// on a small table of its own, apart from the configuration's keys: row kinds, the text of
// types and ranges, loading, checking with its error text, numeric bounds and writing.
#include "config_table.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

namespace canefollow::config_detail {
namespace {

struct Toy {
  double gain = 1.0;
  int count = 2;
  RangeConfig band{0.0, 1.0};
  std::string name = "a";
  Switch mode = Switch::kAuto;
  double margin = 0.5;
};

const Table<Toy>& toy_table() {
  using Owner = Toy;
  static const Table<Toy> table{
      CF_PARAM(gain, in_range(0, 10), "a gain"),
      // A section's rows stay together: the writer opens each nested map once.
      CF_KEY("group.count", count, in_range(1, 5), "a count"),
      CF_KEY("group.margin", margin, above_up_to(0, 2), "a margin"),
      CF_PARAM(band, ordered_within(-1, 1), "a band"),
      CF_PARAM(name, non_empty(), "a name"),
      CF_PARAM(mode, any_value(), "a mode"),
  };
  return table;
}

/// The ConfigError text of `f()`, or "accepted".
template <class F>
std::string error_of(F f) {
  try {
    f();
    return "accepted";
  } catch (const ConfigError& e) {
    return e.what();
  }
}

TEST(ConfigTable, RowsGiveTheirTypeAndRangeText) {
  const auto& t = toy_table();
  ASSERT_EQ(t.size(), 6u);
  EXPECT_EQ(t[0].key, "gain");
  EXPECT_EQ(t[0].type, "float");
  EXPECT_EQ(t[0].range, "[0, 10]");
  EXPECT_EQ(t[1].key, "group.count");
  EXPECT_EQ(t[1].type, "int");
  EXPECT_TRUE(t[1].integer);
  EXPECT_EQ(t[2].range, "(0, 2]");
  EXPECT_EQ(t[3].type, "[min, max] float");
  EXPECT_EQ(t[3].range, "min <= max, each in [-1, 1]");
  EXPECT_EQ(t[4].type, "string");
  EXPECT_EQ(t[4].range, "not empty");
  EXPECT_FALSE(t[4].set_number);  // not numeric: no bounds, no setter
  // An enum row allowing any value documents its names.
  EXPECT_EQ(t[5].type, "one of: auto, on, off");
  EXPECT_EQ(t[5].range, "auto, on, off");
}

TEST(ConfigTable, LoadsNestedKeysAndNamesTheKnownOnesForAnUnknownKey) {
  Toy toy;
  std::set<std::string> seen;
  load_map(toy_table(), YAML::Load("gain: 2.5\ngroup: {count: 3}\nmode: on\n"), toy, "", "", seen);
  EXPECT_EQ(toy.gain, 2.5);
  EXPECT_EQ(toy.count, 3);
  EXPECT_EQ(toy.mode, Switch::kOn);
  EXPECT_EQ(seen, (std::set<std::string>{"gain", "group.count", "mode"}));
  EXPECT_EQ(
      error_of([&] { load_map(toy_table(), YAML::Load("group: {size: 1}"), toy, "", "", seen); }),
      "config: unknown key 'group.size' (known: count, margin)");
  EXPECT_EQ(error_of([&] { load_map(toy_table(), YAML::Load("gain: fast"), toy, "p.", "", seen); }),
            "config: p.gain = 'fast' is not a number");
  EXPECT_EQ(error_of([&] { load_map(toy_table(), YAML::Load("mode: maybe"), toy, "", "", seen); }),
            "config: mode = 'maybe' is not allowed (allowed: auto, on, off)");
}

TEST(ConfigTable, ChecksNameTheKeyTheValueAndTheRange) {
  const auto check = [](Toy toy) { return error_of([&] { check_all(toy_table(), toy, "x."); }); };
  EXPECT_EQ(check(Toy{}), "accepted");
  Toy toy;
  toy.gain = 11.0;
  EXPECT_EQ(check(toy), "config: x.gain = 11 must be in [0, 10]");
  toy = Toy{};
  toy.gain = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(check(toy), "config: x.gain = .nan must be finite");
  toy = Toy{};
  toy.band = {0.5, 0.2};
  EXPECT_EQ(check(toy), "config: x.band = [0.5, 0.2] must have min <= max");
  toy = Toy{};
  toy.name.clear();
  EXPECT_EQ(check(toy), "config: x.name = '' must not be empty");
  toy = Toy{};
  toy.margin = 0.0;
  EXPECT_EQ(check(toy), "config: x.group.margin = 0 must be in (0, 2]");
}

// Open ends are the nearest allowed double; at both bounds the check accepts, one double
// beyond them it refuses.
TEST(ConfigTable, BoundsAreTheExtremesTheCheckAccepts) {
  for (const auto& p : toy_table()) {
    if (!p.set_number) continue;
    const Bounds b = p.bounds(Toy{}).value();
    SCOPED_TRACE(p.key);
    for (const double v : {b.lo, b.hi}) {
      Toy toy;
      p.set_number(toy, v);
      EXPECT_NO_THROW(p.check(toy, p.key));
    }
    const double inf = std::numeric_limits<double>::infinity();
    for (const double v : {std::nextafter(b.lo, -inf), std::nextafter(b.hi, inf)}) {
      Toy toy;
      p.set_number(toy, p.integer ? std::round(v < b.lo ? b.lo - 1 : b.hi + 1) : v);
      EXPECT_THROW(p.check(toy, p.key), ConfigError);
    }
  }
  EXPECT_EQ(toy_table()[2].bounds(Toy{})->lo, std::nextafter(0.0, 1.0));
}

TEST(ConfigTable, WritesNestedMapsWithTheDocsAsComments) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  emit_map(toy_table(), out, Toy{}, {{"group", "a group"}}, true);
  out << YAML::EndMap;
  const std::string text = out.c_str();
  EXPECT_NE(text.find("gain: 1.0  # a gain (allowed: [0, 10])"), std::string::npos) << text;
  EXPECT_NE(text.find("group:  # a group\n  count: 2  # a count (allowed: [1, 5])"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("band: [0.0, 1.0]"), std::string::npos) << text;
  // What is written loads back to the same values.
  Toy back;
  back.gain = 7.0;
  std::set<std::string> seen;
  load_map(toy_table(), YAML::Load(text), back, "", "", seen);
  EXPECT_EQ(back.gain, 1.0);
  EXPECT_EQ(seen.size(), toy_table().size());
}

}  // namespace
}  // namespace canefollow::config_detail
