#pragma once
// The scenario file room: reading what a tracker's scenario adds (targets,
// clutter, recorded detections, the tracker), each refused at its line.
#include "chaostrack/scenarios/file/yaml_reader.hpp"

#include <filesystem>
#include <vector>

namespace chaostrack::scenarios::detail {

// `targets:`: ids unique, not "clutter"; each source in space (not Lorenz).
std::vector<TargetSpec> read_targets(const YamlReader &r, const YAML::Node &node,
                                     const std::filesystem::path &base);
ClutterSpec read_clutter(const YamlReader &r, const YAML::Node &node);
DetectionsSource read_detections_source(const YamlReader &r, const YAML::Node &node);
TrackerSpec read_tracker(const YamlReader &r, const YAML::Node &node);

} // namespace chaostrack::scenarios::detail
