// A run-time plugin with one predictor: per axis, the least-squares line
// through the last n valid samples, extrapolated to each time asked for.
// Built against an installed chaostrack (CMakeLists.txt here) and loaded with
//   chaostrack run line-fit.yaml --plugin build/line_fit.so
#include <chaostrack/predictor/plugin.hpp>

#include <cmath>
#include <deque>
#include <memory>
#include <optional>
#include <utility>

namespace {

using namespace chaostrack::predictor;

struct LineFitOptions {
  int samples = 5; // n
  static const ParameterTable<LineFitOptions> &parameters() {
    static const auto table = ParameterTable<LineFitOptions>().add(
        "samples", [](LineFitOptions &o) -> int & { return o.samples; }, Range::between(2, 1000),
        "", "valid samples the line is fitted to");
    return table;
  }
};

class LineFit final : public ScalarPredictor {
public:
  explicit LineFit(const LineFitOptions &o) : n_(static_cast<std::size_t>(o.samples)) {}

  std::optional<double> step(double t, std::optional<double> z, double t_next) override {
    if (z) {
      window_.emplace_back(t, *z);
      if (window_.size() > n_)
        window_.pop_front();
    }
    if (window_.empty())
      return std::nullopt;
    fit();
    return at(t_next);
  }

  bool forecast(const std::vector<double> &times, ScalarForecast &out) override {
    if (window_.empty())
      return false;
    out.mean.resize(times.size());
    out.variance.clear(); // no honest variance
    for (std::size_t i = 0; i < times.size(); ++i)
      out.mean[i] = at(times[i]);
    return true;
  }

private:
  // Slope and value at the mean time (one sample: a constant).
  void fit() {
    double mt = 0, mz = 0;
    for (const auto &[t, z] : window_)
      mt += t, mz += z;
    mt /= window_.size(), mz /= window_.size();
    double stt = 0, stz = 0;
    for (const auto &[t, z] : window_)
      stt += (t - mt) * (t - mt), stz += (t - mt) * (z - mz);
    mean_t_ = mt, mean_z_ = mz, slope_ = stt > 0 ? stz / stt : 0.0;
  }
  double at(double t) const { return mean_z_ + slope_ * (t - mean_t_); }

  std::size_t n_;
  std::deque<std::pair<double, double>> window_;
  double mean_t_ = 0, mean_z_ = 0, slope_ = 0;
};

void register_line_fit() {
  predictor_registry().add(
      per_axis_type("line-fit", "least-squares line through the last n samples (a plugin)",
                    LineFitOptions::parameters(),
                    [](const LineFitOptions &o) { return std::make_unique<LineFit>(o); }));
}

} // namespace

CHAOSTRACK_PLUGIN(register_line_fit)
