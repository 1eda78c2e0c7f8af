#pragma once
// The tracks room: recorded detections, a scan a time, as a tracker takes
// them (a user's radar log, or the detections another tool tracked), and
// the truths they came from. A detection file is CSV with a header, one
// detection a row: t, x, y, z (s; m in the local frame), optionally `origin`
// (a target id, or `clutter`: kept for scoring and plots only, never shown
// to a tracker), and optionally its covariance, as one `sigma` (m, every
// axis) or the six `sxx, sxy, sxz, syy, syz, szz` (m^2); or a radar's
// readings (RadarForm). Rows of the same t
// are one scan; times never decrease. Columns are found by name in any case
// and order; others are ignored. A truth file has t, target, x, y, z.
#include <Eigen/Core>

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace chaostrack::scenarios {

struct Detection {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::optional<Eigen::Matrix3d> covariance; // symmetric, positive semi-definite
  std::string origin;                        // a target id, "clutter", or "" (unknown)
};

struct DetectionScan {
  double t = 0;
  std::vector<Detection> detections;
};

// A radar's log: `range, azimuth, elevation` (m, deg, deg; azimuth from
// the x axis towards y, elevation above the x-y plane) in place of x, y, z,
// converted about the radar's site; each row's covariance the converted
// J diag(sigma^2) J^T of its `range_sigma, azimuth_sigma, elevation_sigma`
// columns (m, deg, deg) where it has them, else of these.
struct RadarForm {
  Eigen::Vector3d site = Eigen::Vector3d::Zero();                 // m
  double range_sigma = 0, azimuth_sigma = 0, elevation_sigma = 0; // m, deg, deg
};

// Throws ScenarioError naming file:line:column for a missing column, a
// non-number, NaN, a time before the previous row's, a negative sigma, a
// covariance that is not symmetric (within 1e-9 of its scale) and positive
// semi-definite, or a radar's columns without `radar` (its site).
std::vector<DetectionScan> load_detections_csv(const std::filesystem::path &path,
                                               const std::optional<RadarForm> &radar = {});

// The same format, written whole or not at all (sim::AtomicOutputFile):
// `sigma` where every covariance is a multiple of the identity, else the six.
void write_detections_csv(const std::filesystem::path &path,
                          const std::vector<DetectionScan> &scans);

// Per target id, its times and positions in order. Throws ScenarioError as
// load_detections_csv does, and for a target's time that repeats or goes back.
struct TargetTruth {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> position;
};
std::map<std::string, TargetTruth> load_truths_csv(const std::filesystem::path &path);

} // namespace chaostrack::scenarios
