#pragma once
// Room otp_ssct: the paper's method (Algorithm 1) and the window it learns on.
// OTP-SSCT (paper Algorithm 1) for one coordinate: a Volterra model on a
// delay embedding, identified at every step on a dynamically sized window of
// the newest samples, with spatiotemporal weights and residual compensation.
// A horizon iterates the identified model on its own predictions (Eq. 2);
// Eq. 24's correction, learnt on observed phase points, is not applied to a
// phase point holding an iterate (as for a stand-in). No variance.
#include "chaostrack/predictor/identification/identification.hpp"
#include "chaostrack/predictor/identification/particle_swarm.hpp"
#include "chaostrack/predictor/identification/volterra.hpp"
#include "chaostrack/predictor/otp_ssct/dynamic_split_window.hpp"
#include "chaostrack/predictor/otp_ssct/residual_compensator.hpp"
#include "chaostrack/predictor/otp_ssct/window_support.hpp"
#include "chaostrack/predictor/predictor.hpp"
#include "chaostrack/predictor/registry.hpp"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace chaostrack::predictor {

// The embedding and window (WindowSettings): the paper's values are settable
// (Lorenz tau 8, m 5; UAV tau 5/6/6, m 2); min_window 0 = (m - 1) tau + D + 2,
// so there are more phase points than kernels.
struct OtpSsctOptions : WindowSettings {
  int order = 3; // p
  bool constant = false;
  // Spatiotemporal weights (Eqs. 15-17, 22): sigma (samples) and rho (0 = the
  // median relative change over sigma samples in the window).
  bool spatiotemporal_weights = true;
  int sigma = 3;
  double rho = 0.0;
  bool residual_compensation = true; // Eqs. 23-25
  // Identification: the PSO (faithful) or the exact WLS of the same fitness;
  // experiment 2 swaps the PSO for another population search (same budget,
  // box, warm start and stopping rule, the search's own start).
  bool exact = false;
  enum class Search { pso, ipso, ga, bas } search = Search::pso;
  PsoOptions pso;           // the first identification: the paper's strategy, pso.iterations
  int warm_iterations = 30; // later ones: warm start from the saved optimum, at most this many,
  int stall_iterations = 5; // and stop once 5 iterations improved the best by < 1e-6 relative
  // Windows are centred on their mean and scaled by their largest deviation
  // before the features are built, so kernels are O(1) whatever the units.
  bool normalise = true;
  void validate() const; // throws ParameterError naming the key
  static const ParameterTable<OtpSsctOptions> &parameters();
};

OtpSsctOptions::Search parse_search(const std::string &name); // throws std::invalid_argument
std::string to_string(OtpSsctOptions::Search search);

class OtpSsctPredictor final : public ScalarPredictor {
public:
  explicit OtpSsctPredictor(OtpSsctOptions options);
  std::optional<double> step(double t, std::optional<double> value, double t_next) override;
  // identifications, fallbacks, window (its length now), tau and m chosen.
  std::vector<std::pair<std::string, double>> counters() const override;
  bool forecast(const std::vector<double> &times, ScalarForecast &out) override;
  // Into the kept history (as WindowHistory::insert): the next
  // identification sees it; it has no online error.
  bool insert(double t, double value) override;

  // Inspection, for tests and reports.
  const std::optional<VolterraStructure> &structure() const { return structure_; }
  const Eigen::VectorXd &kernels() const { return kernels_; }
  int window_length() const { return window_length_; }
  int fallbacks() const { return fallbacks_; }
  long identifications() const { return identifications_; }

private:
  void start(); // chooses the embedding and sizes everything, once
  void make_searches();
  double identify_and_predict();
  void push(double value, bool observed);

  OtpSsctOptions o_;
  // History ring, contiguous: samples [begin_, end_) of buffer_.
  Eigen::VectorXd buffer_, model_error_, final_error_;
  int begin_ = 0, end_ = 0, history_limit_ = 0;
  long count_ = 0;
  std::optional<VolterraStructure> structure_;
  std::optional<DynamicSplitWindow> window_;
  std::unique_ptr<Identifier> first_search_, warm_search_;
  WeightedLeastSquares wls_;
  ResidualCompensator compensator_;
  Eigen::VectorXd kernels_, z_, y_, beta_, partial_, errors_, recency_;
  int recency_length_ = 0;
  IdentificationResult result_;
  Eigen::MatrixXd X_;
  Eigen::RowVectorXd newest_;
  std::vector<double> changes_;
  std::vector<int> points_, rows_; // rows_: window rows the identification uses
  std::vector<char> observed_;     // per buffer_ entry: 0 = a stand-in for a missing sample
  std::optional<double> pending_model_, pending_final_; // predictions of the next sample
  bool pending_from_standin_ = false;                   // made from a phase point with a stand-in
  int window_length_ = 0, fallbacks_ = 0;
  long identifications_ = 0;
  // The last step: its times, whether it predicted, its window's normalisation.
  double t_ = 0, t_next_ = 0;
  bool predicted_ = false;
  Normalisation norm_;
  std::vector<double> iterates_;
};

// otp-ssct (the PSO and the other identifiers) and otp-ssct-wls.
void register_otp_ssct(PredictorRegistry &registry);

} // namespace chaostrack::predictor
