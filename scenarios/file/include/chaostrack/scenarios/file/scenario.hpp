#pragma once
// The scenario file room: the scenario as its file declares it.
// A scenario: what flies, how it is sensed, which predictors are compared and
// how they are scored. The YAML format is documented in scenarios/README.md.
#include "chaostrack/metrics/gospa.hpp"
#include "chaostrack/metrics/metrics.hpp"
#include "chaostrack/predictor/factory.hpp"
#include "chaostrack/predictor/tracking/tracker.hpp"
#include "chaostrack/scenarios/file/expectation.hpp"
#include "chaostrack/sim/maneuver.hpp"
#include "chaostrack/sim/schedule_spec.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace chaostrack::scenarios {

// Bad scenario input: the message starts with "file:line:column: ".
class ScenarioError : public std::invalid_argument {
public:
  using std::invalid_argument::invalid_argument;
};

struct IntegratorSpec {
  std::string method = "cvode-adams"; // sim::integrator_methods()
  double rtol = 1e-8, atol = 1e-8;
  double step = 0.0; // rk4 step, s; 0 = the sampling interval
};

struct UavSource {
  // x, y, z (m), v (m/s), theta, psi (deg).
  std::array<double, 6> initial{0.0, 0.0, 1000.0, 30.0, 0.0, 0.0};
  double gravity = 9.80665;
  sim::GuidanceLaw guidance;
  std::vector<sim::ScriptSegment> maneuvers;
  // ERKStep by default: a restart at every control change costs it nothing
  // (sim/README.md: faster and more accurate than CVODE here).
  IntegratorSpec integrator{"arkode-dormand-prince", 1e-8, 1e-8, 0.0};
};

struct LorenzSource {
  double sigma = 10.0, r = 28.0, b = 8.0 / 3.0;
  std::array<double, 3> initial{1.0, 0.0, 0.0};
  std::string observe = "x"; // x | y | z | xyz
  IntegratorSpec integrator;
};

// A recorded track: CSV, or a flight log (IGC, GPX) read as geodetic.
struct CsvSource {
  std::string format = "csv";   // csv | igc | gpx (the source's type)
  std::string file;             // as written, relative to the scenario file
  std::string altitude = "gps"; // igc: gps | pressure
  // auto | xyz | geodetic | map (column_map: role -> header name or "#N"); see TrackFormat
  std::string columns = "auto";
  std::map<std::string, std::string> column_map;
  std::string time_unit = "s";  // s | ms | iso8601
  std::string observe = "xyz";  // csv: xyz, or one axis x | y | z (a track of t and that column)
  bool time_unit_given = false; // written in the file (else a step that looks like ms is warned)
  // linear: onto the grid t0 + k dt by linear interpolation (dt: the sampling
  // interval, default the median step); none: the recorded times as they are.
  std::string resample = "linear";
  std::optional<std::array<double, 3>> origin; // lat, lon (deg), alt (m); default: first sample
  // Recorded samples further apart than this are a gap (missing grid samples);
  // default 1.5 sampling intervals, so timestamp jitter is not a gap.
  std::optional<double> max_gap;
  // The run starts this share of the recording's duration after its first
  // sample (a varied flight's seeded cut, vary: all); none: at the first.
  std::optional<double> start_share;
};

// A truth drawn from a Kalman filter's own motion model (sim/kinematic.hpp):
// a matched filter is the optimal predictor on it.
struct KinematicSource {
  std::string model = "cv";   // cv (white-noise acceleration) | ca (Wiener-process acceleration)
  double process_noise = 1.0; // q: m/s^2 (cv), m/s^2 per step (ca)
  std::array<double, 3> position{0.0, 0.0, 1000.0}, velocity{30.0, 0.0, 0.0},
      acceleration{0.0, 0.0, 0.0};   // acceleration: ca only
  std::optional<std::uint64_t> seed; // default: derived from the scenario's seed
};

using Source = std::variant<UavSource, LorenzSource, CsvSource, KinematicSource>;

// The most samples a run takes, given or made by duration / interval: a day
// at 50 Hz (4.32e6) fits; the series alone (truth, measurements, the
// simulated states) then stays under 1 GiB.
inline constexpr int kMaxSamples = 5000000;
// What a run's predictions may hold (means, covariances, flags per sample,
// predictor and horizon): run_scenario refuses more before allocating. With
// the largest series (under 1 GiB) a run stays under 2 GiB.
inline constexpr double kMaxPredictionBytes = 1.0 * (1 << 30);

struct Sampling {
  std::optional<double> interval; // s; default 0.2 (uav), 0.02 (lorenz), median step (csv)
  std::optional<double> duration; // s; default the script (uav) or the recording (csv)
  std::optional<int> samples;     // instead of duration; lorenz default 700, kinematic 301
};

// A radar at a fixed site (sim::RadarModel); angles in degrees here.
struct RadarSpec {
  std::array<double, 3> site{0.0, 0.0, 0.0};         // m
  double range_sigma = 0.0;                          // m
  double azimuth_sigma = 0.0, elevation_sigma = 0.0; // deg
  std::optional<double> range_rate_sigma;            // m/s; given: the range rate is read
  double detection_probability = 1.0;
  std::optional<double> max_range;                    // m; none: unlimited
  double boresight = 0.0, half_width = 180.0;         // deg, the azimuth field of view
  double min_elevation = -90.0, max_elevation = 90.0; // deg
  bool covariance = false; // give predictors each measurement's converted covariance
  std::optional<std::uint64_t> seed, detection_seed;
};

// Each measurement arrives delay + jitter after it was taken (sim::LatencyModel).
struct LatencySpec {
  double delay = 0.0, jitter = 0.0;     // s
  std::string distribution = "uniform"; // uniform | exponential
  std::optional<std::uint64_t> seed;
};

// A sensor's false alarms (sim::ClutterModel), Poisson per scan: `rate` (mean
// per scan) or `density` (per unit of measurement space). A radar's are
// uniform over its field of view (range, azimuth, elevation; it needs a
// max_range); a position sensor's uniform in `box` (lo x, y, z, hi x, y, z),
// or else in the truths' bounding box widened by `margin`.
struct ClutterSpec {
  std::optional<double> rate, density;
  std::optional<std::array<double, 6>> box; // m
  double margin = 500;                      // m
  std::optional<std::uint64_t> seed;        // default: derived from the scenario's
};

struct SensorSpec {
  std::optional<double> interval; // default: the sampling interval
  std::array<double, 3> sigma{0.0, 0.0, 0.0};
  std::optional<std::uint64_t> gaussian_seed;
  std::string outlier_model = "none"; // none | contamination | student-t
  double outlier_rate = 0.0, outlier_scale = 0.0, outlier_dof = 3.0;
  std::optional<std::uint64_t> outlier_seed;
  // Dropouts in bursts of dropout_burst samples: given as the probability a
  // burst starts at a valid sample, or as the expected missing fraction
  // (sim::DropoutModel::for_missing_fraction turns one into the other).
  double dropout_probability = 0.0;
  std::optional<double> dropout_missing_fraction;
  int dropout_burst = 1;
  std::optional<std::uint64_t> dropout_seed;
  std::array<double, 3> bias{0.0, 0.0, 0.0};
  double quantization = 0.0;
  std::optional<RadarSpec> radar; // replaces the Gaussian noise
  std::optional<LatencySpec> latency;
  std::optional<ClutterSpec> clutter; // false alarms (a tracker's scenario only)
};

// One target of several (`targets:`): a source as `source:` takes, its id,
// and the span of the run it lives in (births and deaths).
struct TargetSpec {
  std::string id;
  Source source;
  std::optional<double> start, end; // s from the run's start; default: the whole run
};

// Recorded detections as a tracker's input (scenarios/README "Detection
// files"): the detection file and, for scoring, the truths file (optional).
struct DetectionsSource {
  std::string file, truths; // as written, relative to the scenario file
  // A radar's log (range, azimuth, elevation columns): its site (m) and the
  // sigmas of rows that state none (m, deg, deg).
  std::optional<std::array<double, 3>> site;
  double range_sigma = 0, azimuth_sigma = 0, elevation_sigma = 0;
};

// `tracker:`: every predictor of the scenario tracks in a tracker of its own
// (these options), all on the same scans. Pd and the clutter density of
// PDA and JPDA default to the sensor's (its detection probability; its
// clutter's mean over its measurement space's volume).
struct TrackerSpec {
  predictor::tracking::TrackerOptions options;
  bool detection_probability_given = false, clutter_density_given = false;
  metrics::GospaParameters gospa;
};

// Horizons: `horizons` in samples, or `horizons_s` in seconds (each rounded
// to the nearest whole number of sample intervals, ties up, at least 1; the run's
// resolved scenario lists them in samples). Horizon 1, the next sample, is
// always scored.
constexpr int kMaxHorizon = 10000; // samples
// Entries of the list: each costs a prediction matrix per predictor, which
// check_prediction_memory bounds; nees.png draws at most 8 of them.
constexpr std::size_t kMaxHorizons = 128;
struct MetricsSpec {
  metrics::MetricOptions options;
  bool against_measurements = false;
  std::vector<int> horizons{1};
  std::vector<double> horizons_s; // if given, replaces `horizons`
};

struct OutputsSpec {
  bool trajectory_csv = true;
  bool metrics_csv = true;
  bool plots = true; // trajectory, errors, block MAE, step time (PNG)
  bool video = true; // the error video (MP4)
};

struct Scenario {
  std::string name;
  std::string description;
  std::uint64_t seed = 1;
  std::vector<std::string> plugins; // absolute paths, loaded by parse_scenario
  // Where its Python predictor types came from (`--python`, absolute paths),
  // set by the command that loaded them: saved as a comment saying how to
  // run the file again, and in metrics.json; not read from a file.
  std::vector<std::string> python_files;
  Source source;                              // the only target, or the first of `targets`
  std::vector<TargetSpec> targets;            // several targets (a tracker's scenario)
  std::optional<DetectionsSource> detections; // recorded detections instead of a source
  std::optional<TrackerSpec> tracker;         // absent: the single-target run
  Sampling sampling;
  SensorSpec sensor;
  std::vector<predictor::PredictorSpec> predictors;
  MetricsSpec metrics;
  OutputsSpec outputs;
  std::vector<Expectation> expect; // bounds the run must meet (exit 3 otherwise)
  // A predictor that scores nothing fails the run (exit 1) unless this is set.
  bool allow_unscored = false;
  std::filesystem::path base_directory; // where relative paths resolve
  // Load warnings, "file:line:column: warning: ..." (e.g. a bank of 0.61
  // deg: radians meant?); not saved.
  std::vector<std::string> warnings;
};

// Number of observed axes: 1 for a Lorenz source observing one coordinate, else 3.
int scenario_axes(const Scenario &scenario);

// Parses YAML text; `file` names it in messages. Throws ScenarioError.
Scenario parse_scenario(const std::string &text, const std::string &file,
                        const std::filesystem::path &base_directory = ".");
Scenario load_scenario(const std::filesystem::path &path);
// YAML that parse_scenario reads back to the same scenario, with every
// default written out.
std::string save_scenario(const Scenario &scenario);
// One predictor entry from YAML (`{type: imm, measurement_noise: 2}`, or a
// bare type name), read as a scenario's entries are; errors name `what`.
predictor::PredictorSpec parse_predictor_spec(const std::string &text, const std::string &what,
                                              int axes = 3);
// One predictor entry as a YAML flow map, as save_scenario writes it.
std::string predictor_yaml(const predictor::PredictorSpec &spec);

} // namespace chaostrack::scenarios
