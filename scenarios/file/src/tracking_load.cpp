// The scenario file: what a tracker's scenario adds, its targets, the
// sensor's clutter, recorded detections and the tracker itself.
#include "chaostrack/scenarios/file/tracking_load.hpp"

#include "chaostrack/sim/clutter.hpp"
#include "chaostrack/sim/simulator.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <map>

namespace chaostrack::scenarios::detail {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
} // namespace

std::vector<TargetSpec> read_targets(const YamlReader &r, const YAML::Node &node,
                                     const std::filesystem::path &base) {
  r.expect_sequence(node, "targets");
  if (node.size() < 1)
    r.fail(node, "targets is empty: list at least one, each {id: ..., source: {...}}");
  std::vector<TargetSpec> targets;
  std::map<std::string, YAML::Mark> seen;
  for (const auto &item : node) {
    r.expect_map(item, "a target", {"id", "start", "end", "source"});
    TargetSpec t;
    if (!item["id"])
      r.fail(item, "a target needs an id (it names the target in every output)");
    t.id = r.text(item["id"], "a target's id");
    if (t.id.empty() || t.id == "clutter" || t.id.find_first_of(",\"\n\r") != std::string::npos)
      r.fail(item["id"], fmt::format("target id '{}' must be non-empty, not 'clutter' (a false "
                                     "alarm's origin) and hold no comma, quote or line break",
                                     t.id));
    if (const auto it = seen.find(t.id); it != seen.end())
      r.fail(item["id"], fmt::format("target id '{}' is given twice (first at line {})", t.id,
                                     it->second.line + 1));
    seen.emplace(t.id, item["id"].Mark());
    if (item["start"])
      t.start = r.bounded(item, "start", 0, 0, sim::kMaxFlightDuration, sim::Quantity::time);
    if (item["end"])
      t.end = r.bounded(item, "end", 0, 0, sim::kMaxFlightDuration, sim::Quantity::time, true);
    if (t.start && t.end && !(*t.start < *t.end))
      r.fail(item["end"], fmt::format("target '{}' ends at {} s, not after its start {} s", t.id,
                                      *t.end, *t.start));
    t.source = read_source(r, item, base);
    if (std::holds_alternative<LorenzSource>(t.source))
      r.fail(item["source"], "a tracker's targets fly in space: uav3dof, waypoints, kinematic or a "
                             "recorded track, not lorenz");
    if (const auto *c = std::get_if<CsvSource>(&t.source); c && c->observe != "xyz")
      r.fail(item["source"], "a tracker's recorded target needs x, y and z (observe: xyz)");
    targets.push_back(std::move(t));
  }
  return targets;
}

ClutterSpec read_clutter(const YamlReader &r, const YAML::Node &node) {
  r.expect_map(node, "clutter", {"rate", "density", "box", "margin", "seed"});
  ClutterSpec c;
  if (node["rate"] && node["density"])
    r.fail(node, "give clutter rate (false alarms per scan) or density (per unit of measurement "
                 "space), not both");
  if (!node["rate"] && !node["density"])
    r.fail(node, "clutter needs a rate (false alarms per scan) or a density");
  if (node["rate"])
    c.rate = r.bounded(node, "rate", 0, 0, sim::kMaxClutterPerScan);
  if (node["density"])
    c.density = r.bounded(node, "density", 0, 0, kInf, false, true);
  if (const auto box = node["box"]) {
    r.expect_sequence(box, "clutter box");
    if (box.size() != 6)
      r.fail(box, fmt::format("clutter box is [x lo, y lo, z lo, x hi, y hi, z hi] (m), got {} "
                              "numbers",
                              box.size()));
    std::array<double, 6> b{};
    for (std::size_t i = 0; i < 6; ++i) {
      b[i] = r.number(box[i], "a clutter box corner", sim::Quantity::length);
      if (!(std::abs(b[i]) <= sim::kMaxLength))
        r.fail(box[i], fmt::format("clutter box corners must be within {:g} m, got {}",
                                   sim::kMaxLength, b[i]));
    }
    for (int a = 0; a < 3; ++a)
      if (!(b[a] < b[a + 3]))
        r.fail(box, fmt::format("clutter box: axis {} runs from {} to {} m; lo must be below hi",
                                "xyz"[a], b[a], b[a + 3]));
    c.box = b;
  }
  c.margin = r.bounded(node, "margin", c.margin, 0, sim::kMaxLength, sim::Quantity::length);
  c.seed = r.optional_seed(node, "seed");
  return c;
}

DetectionsSource read_detections_source(const YamlReader &r, const YAML::Node &node) {
  r.expect_map(node, "detections",
               {"file", "truths", "site", "range_sigma", "azimuth_sigma", "elevation_sigma"});
  DetectionsSource d;
  if (!node["file"])
    r.fail(node, "detections needs a file (CSV: t, x, y, z, ...; scenarios/README.md)");
  d.file = r.text(node["file"], "the detection file");
  d.truths = r.text(node, "truths", "");
  if (node["site"]) {
    d.site = r.triple(node, "site", {0, 0, 0}, sim::Quantity::length);
    for (double v : *d.site)
      if (!(std::abs(v) <= sim::kMaxLength))
        r.fail(node["site"], fmt::format("a site's coordinates must be within {:g} m, got {}",
                                         sim::kMaxLength, v));
  }
  d.range_sigma = r.bounded(node, "range_sigma", 0, 0, kInf, sim::Quantity::length);
  d.azimuth_sigma = r.bounded(node, "azimuth_sigma", 0, 0, 90, sim::Quantity::angle);
  d.elevation_sigma = r.bounded(node, "elevation_sigma", 0, 0, 90, sim::Quantity::angle);
  if (!d.site && (node["range_sigma"] || node["azimuth_sigma"] || node["elevation_sigma"]))
    r.fail(node, "the polar sigmas are a radar log's: give its site too");
  return d;
}

TrackerSpec read_tracker(const YamlReader &r, const YAML::Node &node) {
  r.expect_map(node, "tracker",
               {"association", "gate_probability", "max_speed", "confirm_hits", "confirm_scans",
                "delete_misses", "max_position_std", "detection_probability", "clutter_density",
                "max_events", "gospa"});
  TrackerSpec s;
  auto &o = s.options;
  o.association = r.choice(node, "association", o.association, {"nearest", "gnn", "pda", "jpda"});
  o.gate_probability = r.bounded(node, "gate_probability", o.gate_probability, 0, 1, true, true);
  o.max_speed = r.bounded(node, "max_speed", o.max_speed, 0, 1e5, sim::Quantity::speed, true);
  o.confirm_hits = r.whole(node, "confirm_hits", o.confirm_hits, 1, 1000);
  o.confirm_scans = r.whole(node, "confirm_scans", o.confirm_scans, 1, 1000);
  if (o.confirm_hits > o.confirm_scans)
    r.fail(node["confirm_hits"],
           fmt::format("tracker confirm_hits {} is more than confirm_scans {} (M of N: M <= N)",
                       o.confirm_hits, o.confirm_scans));
  o.delete_misses = r.whole(node, "delete_misses", o.delete_misses, 1, 100000);
  if (node["max_position_std"])
    o.max_position_std =
        r.bounded(node, "max_position_std", 0, 0, kInf, sim::Quantity::length, true);
  s.detection_probability_given = static_cast<bool>(node["detection_probability"]);
  if (s.detection_probability_given)
    o.detection_probability =
        r.bounded(node, "detection_probability", o.detection_probability, 0, 1, true);
  s.clutter_density_given = static_cast<bool>(node["clutter_density"]);
  if (s.clutter_density_given)
    o.clutter_density = r.bounded(node, "clutter_density", 0, 0, kInf, false, true);
  o.max_events = static_cast<std::size_t>(r.whole(node, "max_events", 100000, 1, 100000000));
  if (const auto g = node["gospa"]) {
    r.expect_map(g, "tracker gospa", {"c", "p", "alpha"});
    s.gospa.c = r.bounded(g, "c", s.gospa.c, 0, kInf, sim::Quantity::length, true, true);
    s.gospa.p = r.bounded(g, "p", s.gospa.p, 1, 100);
    s.gospa.alpha = r.bounded(g, "alpha", s.gospa.alpha, 0, 2, true);
  }
  return s;
}

} // namespace chaostrack::scenarios::detail
