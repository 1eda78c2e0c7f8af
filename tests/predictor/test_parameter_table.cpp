// Parameter declarations: reading, checking and writing through a table.
#include "chaostrack/predictor/parameter_table.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace chaostrack::predictor;

namespace {

struct Inner {
  double gain = 0.5;
};
struct Toy {
  int window = 20;
  double noise = 1.0;
  bool on = true;
  std::string mode = "a";
  Inner inner;
};

const ParameterTable<Toy> &toy_table() {
  static const auto inner = ParameterTable<Inner>().add(
      "gain", [](Inner &i) -> double & { return i.gain; }, Range::open(0, 1), "", "a gain");
  static const auto table =
      ParameterTable<Toy>()
          .add(
              "window", [](Toy &t) -> int & { return t.window; }, Range::at_least(3), "samples",
              "w")
          .add(
              "noise", [](Toy &t) -> double & { return t.noise; }, Range::above(0), "m", "sd", true)
          .add(
              "on", [](Toy &t) -> bool & { return t.on; }, Range::any(), "", "switch")
          .choice(
              "mode", {"a", "b"}, [](const Toy &t) { return t.mode; },
              [](Toy &t, const std::string &v) { t.mode = v; }, "mode")
          .include(inner, [](Toy &t) -> Inner & { return t.inner; });
  return table;
}

std::string key_of_error(const Parameters &p, int axis = 0, int axes = 3) {
  Toy t;
  try {
    toy_table().read(p, axis, axes, t);
  } catch (const ParameterError &e) {
    return e.key();
  }
  return "(none)";
}

} // namespace

TEST(Range, DescribesAndContainsByHand) {
  EXPECT_EQ(Range::any().describe(), "any");
  EXPECT_EQ(Range::at_least(0).describe(), ">= 0");
  EXPECT_EQ(Range::above(0).describe(), "> 0");
  EXPECT_EQ(Range::between(0, 1).describe(), "[0, 1]");
  EXPECT_EQ(Range::open(0, 2).describe(), "(0, 2)");
  EXPECT_TRUE(Range::at_least(0).contains(0));
  EXPECT_FALSE(Range::above(0).contains(0));
  EXPECT_TRUE(Range::between(0, 1).contains(1));
  EXPECT_FALSE(Range::open(0, 1).contains(1));
  EXPECT_FALSE(Range::open(0, 1).contains(0));
}

TEST(ParameterTable, DefaultsComeFromTheOptionsStruct) {
  const auto info = toy_table().info();
  ASSERT_EQ(info.size(), 5u);
  EXPECT_EQ(info[0].key, "window");
  EXPECT_EQ(info[0].kind, ParameterKind::integer);
  EXPECT_EQ(std::get<double>(info[0].default_value), 20.0);
  EXPECT_EQ(info[1].kind, ParameterKind::number);
  EXPECT_TRUE(info[1].per_axis);
  EXPECT_EQ(info[2].kind, ParameterKind::flag);
  EXPECT_EQ(std::get<bool>(info[2].default_value), true);
  EXPECT_EQ(info[3].kind, ParameterKind::choice);
  EXPECT_EQ(std::get<std::string>(info[3].default_value), "a");
  EXPECT_EQ(info[4].key, "gain"); // from the included table
  EXPECT_EQ(std::get<double>(info[4].default_value), 0.5);
}

TEST(ParameterTable, ReadsScalarsPerAxisListsAndIncludedFields) {
  Parameters p;
  p.set("window", 30.0);
  p.set("noise", std::vector<double>{1.0, 2.0, 3.0});
  p.set("on", false);
  p.set("mode", std::string("b"));
  p.set("gain", 0.25);
  for (int axis = 0; axis < 3; ++axis) {
    Toy t;
    toy_table().read(p, axis, 3, t);
    EXPECT_EQ(t.window, 30);
    EXPECT_EQ(t.noise, axis + 1.0);
    EXPECT_FALSE(t.on);
    EXPECT_EQ(t.mode, "b");
    EXPECT_EQ(t.inner.gain, 0.25);
  }
}

TEST(ParameterTable, EveryBadValueNamesItsKey) {
  const auto with = [](const std::string &key, ParameterValue v) {
    Parameters p;
    p.set(key, std::move(v));
    return p;
  };
  EXPECT_EQ(key_of_error(with("window", 2.0)), "window");  // below its range
  EXPECT_EQ(key_of_error(with("window", 20.5)), "window"); // not whole
  EXPECT_EQ(key_of_error(with("noise", 0.0)), "noise");    // open at 0
  EXPECT_EQ(key_of_error(with("noise", std::nan(""))), "noise");
  EXPECT_EQ(key_of_error(with("noise", std::vector<double>{1, 2})), "noise"); // 2 of 3 axes
  EXPECT_EQ(key_of_error(with("on", 1.0)), "on");                             // a number for a flag
  EXPECT_EQ(key_of_error(with("mode", std::string("c"))), "mode");
  EXPECT_EQ(key_of_error(with("gain", 1.0)), "gain");
  EXPECT_EQ(key_of_error(with("window", 3.0)), "(none)"); // the bound itself is allowed
}

TEST(ParameterTable, CheckRefusesAnOptionsStructOutOfRange) {
  Toy t;
  t.inner.gain = 2.0;
  try {
    toy_table().check(t);
    FAIL() << "no error";
  } catch (const ParameterError &e) {
    EXPECT_EQ(e.key(), "gain");
    EXPECT_STREQ(e.what(), "parameter 'gain' must be in (0, 1), got 2");
  }
}

TEST(ParameterTable, WritesEverySettingAndListsOnlyAxesThatDiffer) {
  std::vector<Toy> axes(3);
  axes[1].noise = 2.0;
  Parameters out;
  toy_table().write(axes, out);
  EXPECT_EQ(out.values().size(), 5u);
  EXPECT_EQ(std::get<double>(out.values().at("window")), 20.0);
  EXPECT_EQ(std::get<std::vector<double>>(out.values().at("noise")),
            (std::vector<double>{1.0, 2.0, 1.0}));
  EXPECT_EQ(std::get<std::string>(out.values().at("mode")), "a");
  // Read back, the written settings give the same options on every axis.
  for (int a = 0; a < 3; ++a) {
    Toy t;
    t.noise = -1;
    toy_table().read(out, a, 3, t);
    EXPECT_EQ(t.noise, axes[a].noise);
  }
}
