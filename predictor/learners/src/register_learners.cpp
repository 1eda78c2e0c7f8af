// The learners as predictor types: OTP-SSCT's window settings and the
// regressor's own, each declared once, read into one options pair.
#include "chaostrack/predictor/learners/kernel_learners.hpp"
#include "chaostrack/predictor/learners/lstm.hpp"
#include "chaostrack/predictor/learners/windowed_regression.hpp"

namespace chaostrack::predictor {
namespace {

template <class Regressor> struct LearnerOptions {
  WindowedRegressionOptions window;
  Regressor regressor;
};

template <class Model, class Options>
PredictorType learner_type(const char *name, const char *summary,
                           void (*seed_into)(LearnerOptions<Options> &, std::uint64_t) = nullptr) {
  using L = LearnerOptions<Options>;
  static const auto table =
      ParameterTable<L>()
          .include(WindowedRegressionOptions::parameters(),
                   [](L &l) -> WindowedRegressionOptions & { return l.window; })
          .include(Options::parameters(), [](L &l) -> Options & { return l.regressor; });
  return per_axis_type(
      name, summary, table,
      [](const L &l) -> std::unique_ptr<ScalarPredictor> {
        return std::make_unique<WindowedRegressionPredictor>(l.window,
                                                             std::make_unique<Model>(l.regressor));
      },
      seed_into);
}

} // namespace

void register_learners(PredictorRegistry &registry) {
  registry.add(learner_type<Klms, KlmsOptions>(
      "klms", "Kernel least mean squares (quantised, novelty criterion) on OTP-SSCT's window"));
  registry.add(learner_type<Krls, KrlsOptions>(
      "krls", "Kernel recursive least squares (dlib, Engel's ALD) on OTP-SSCT's window"));
  registry.add(learner_type<EpsilonSvr, SvrOptions>(
      "svr", "Epsilon-SVR with the Gaussian kernel (libsvm) on OTP-SSCT's window"));
  registry.add(learner_type<Lstm, LstmOptions>(
      "lstm", "One LSTM layer and a linear read-out (Adam) on OTP-SSCT's window",
      [](LearnerOptions<LstmOptions> &l, std::uint64_t seed) {
        l.regressor.seed = derive_seed(seed, {kWeights});
      }));
}

} // namespace chaostrack::predictor
