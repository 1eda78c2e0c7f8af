// A tracker's scenario: targets, clutter, recorded detections and the
// tracker read, saved and read back the same; bad input refused at its line.
#include "chaostrack/scenarios/file/scenario.hpp"

#include "scenario_error.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>

using namespace chaostrack::scenarios;

namespace {

const std::string kTwoTargets = R"(name: two
targets:
  - id: a
    source: {type: kinematic, position: [0, 0, 1000], velocity: [20, 0, 0]}
  - id: b
    start: 5
    end: 40
    source: {type: kinematic, position: [0, 500, 1000], velocity: [0, -10, 0]}
sampling: {interval: 1, samples: 50}
sensor:
  gaussian: {sigma: 5}
  clutter: {rate: 4, margin: 100, seed: 3}
tracker: {association: jpda, gate_probability: 0.995, confirm_hits: 2, confirm_scans: 3, detection_probability: 0.8, gospa: {c: 30}}
)";

std::string error_of(const std::string &yaml) { return chaostrack::test::scenario_error_of(yaml); }

std::string replaced(std::string text, const std::string &from, const std::string &to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

} // namespace

TEST(TrackingScenario, TargetsClutterAndTrackerAreReadAndSavedAsRead) {
  const auto s = parse_scenario(kTwoTargets, "s.yaml");
  ASSERT_EQ(s.targets.size(), 2u);
  EXPECT_EQ(s.targets[1].id, "b");
  EXPECT_EQ(*s.targets[1].start, 5);
  EXPECT_EQ(*s.targets[1].end, 40);
  ASSERT_TRUE(s.sensor.clutter && s.tracker);
  EXPECT_EQ(*s.sensor.clutter->rate, 4);
  EXPECT_EQ(s.sensor.clutter->margin, 100);
  EXPECT_EQ(s.tracker->options.association, "jpda");
  EXPECT_EQ(s.tracker->options.confirm_hits, 2);
  EXPECT_TRUE(s.tracker->detection_probability_given);
  EXPECT_FALSE(s.tracker->clutter_density_given);
  EXPECT_EQ(s.tracker->gospa.c, 30);
  ASSERT_EQ(s.predictors.size(), 1u); // a tracker's default: the CV Kalman filter
  EXPECT_EQ(s.predictors[0].type, "cv-kalman");
  const std::string saved = save_scenario(s);
  EXPECT_EQ(save_scenario(parse_scenario(saved, "saved.yaml")), saved);
}

TEST(TrackingScenario, BadTrackingInputIsRefusedAtItsLine) {
  EXPECT_EQ(error_of(replaced(kTwoTargets, "  - id: b", "  - id: a")),
            "s.yaml:5:9: target id 'a' is given twice (first at line 3)");
  EXPECT_EQ(error_of(replaced(kTwoTargets, "rate: 4", "rate: -1")),
            "s.yaml:12:19: rate = -1 is out of range [0, 1000000]");
  EXPECT_EQ(error_of(replaced(kTwoTargets, "rate: 4", "rate: .nan")),
            "s.yaml:12:19: rate must be finite, got '.nan'");
  EXPECT_EQ(error_of(replaced(kTwoTargets, "gate_probability: 0.995", "gate_probability: 1")),
            "s.yaml:13:48: gate_probability = 1 is out of range (0, 1)");
  EXPECT_EQ(error_of(replaced(kTwoTargets, "end: 40", "end: 5")),
            "s.yaml:7:10: target 'b' ends at 5 s, not after its start 5 s");
  EXPECT_EQ(error_of(replaced(kTwoTargets, "confirm_hits: 2", "confirm_hits: 4")),
            "s.yaml:13:69: tracker confirm_hits 4 is more than confirm_scans 3 (M of N: M <= N)");
  EXPECT_EQ(error_of(replaced(kTwoTargets, "association: jpda", "association: mht")),
            "s.yaml:13:24: association 'mht' is not one of gnn, jpda, nearest, pda");
  const std::string untracked = replaced(replaced(kTwoTargets, "tracker:", "#"), "  clutter:", "#");
  EXPECT_EQ(error_of(untracked), "s.yaml:3:3: several targets or recorded detections need a "
                                 "tracker: (tracker: {association: gnn})");
  EXPECT_EQ(error_of("name: one\nsource: {type: kinematic}\nsensor: {clutter: {rate: 1}}\n"),
            "s.yaml:3:19: clutter needs a tracker: (the predictors alone take one detection a "
            "sample, always their target's)");
  EXPECT_EQ(error_of(replaced(kTwoTargets, "targets:", "source: {type: kinematic}\ntargets:")),
            "s.yaml:1:1: give source (one target), targets (several) or detections (recorded), "
            "one of them");
  EXPECT_EQ(error_of(replaced(kTwoTargets, "  gaussian: {sigma: 5}", "  radar: {range_sigma: 5}")),
            "s.yaml:12:12: a radar's clutter is uniform over its field of view: give the radar a "
            "max_range");
}
