// The mixture against hand computations with scripted members: Fixed-Share,
// and BOA / ML-Poly with the gradient trick.
#include "chaostrack/predictor/ensemble/mixture.hpp"
#include "chaostrack/predictor/factory.hpp"
#include "chaostrack/predictor/parameters.hpp"

#include "eigen_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using namespace chaostrack::predictor;

namespace {

// A member whose prediction (and forecasts) are a scripted function of the
// time predicted; nullopt: no prediction.
class Scripted final : public Predictor {
public:
  explicit Scripted(std::function<std::optional<double>(double)> f) : f_(std::move(f)) {}
  int dimension() const override { return 1; }
  const Eigen::VectorXd *step(double, const Eigen::Ref<const Eigen::VectorXd> &, bool,
                              double t_next) override {
    const auto v = f_(t_next);
    if (!v)
      return nullptr;
    out_ = Eigen::VectorXd::Constant(1, *v);
    return &out_;
  }
  bool forecast(const std::vector<double> &times, Forecast &out) override {
    out.mean.resize(1, static_cast<Eigen::Index>(times.size()));
    for (std::size_t i = 0; i < times.size(); ++i) {
      const auto v = f_(times[i]);
      if (!v)
        return false;
      out.mean(0, static_cast<Eigen::Index>(i)) = *v;
    }
    out.covariance.clear();
    return true;
  }

private:
  std::function<std::optional<double>(double)> f_;
  Eigen::VectorXd out_;
};

std::unique_ptr<MixturePredictor>
mixture(std::vector<std::function<std::optional<double>(double)>> fs, double share,
        bool calibrated = false) {
  std::vector<std::unique_ptr<Predictor>> members;
  std::vector<std::string> labels;
  for (std::size_t i = 0; i < fs.size(); ++i) {
    members.push_back(std::make_unique<Scripted>(fs[i]));
    labels.push_back("m" + std::to_string(i));
  }
  MixtureOptions o;
  o.rule = MixtureOptions::Rule::fixed_share;
  o.share = share;
  o.calibrated = calibrated;
  return std::make_unique<MixturePredictor>(std::move(members), labels, o);
}

const Eigen::VectorXd one(double v) { return Eigen::VectorXd::Constant(1, v); }

} // namespace

TEST(Mixture, OneUpdateIsExponentialWeightsThenFixedShareByHand) {
  // Members predict 1, 2, 4; the truth is 1.5: losses 0.25, 0.25, 6.25, B^2 = 6.25.
  auto m = mixture(
      {[](double) { return 1.0; }, [](double) { return 2.0; }, [](double) { return 4.0; }}, 0.1);
  const Eigen::VectorXd *first = m->step(0, one(0), true, 1);
  ASSERT_NE(first, nullptr);
  EXPECT_NEAR((*first)[0], 7.0 / 3, 1e-12); // uniform weights
  m->step(1, one(1.5), true, 2);
  const double eta = 1 / (2 * 6.25);
  Eigen::Vector3d w(std::exp(-eta * 0.25), std::exp(-eta * 0.25), std::exp(-eta * 6.25));
  w /= w.sum();
  w = 0.9 * w.array() + 0.1 / 3;
  EXPECT_EIGEN_NEAR(m->weights(), w, 1e-12);
  const Eigen::VectorXd *next = m->step(2, one(1.5), true, 3);
  // The step at 2 scored the prediction made at 1 (for 2) first, then mixed.
  Eigen::Vector3d w2 = w.array() * Eigen::Array3d(std::exp(-eta * 0.25), std::exp(-eta * 0.25),
                                                  std::exp(-eta * 6.25));
  w2 /= w2.sum();
  w2 = 0.9 * w2.array() + 0.1 / 3;
  EXPECT_NEAR((*next)[0], w2.dot(Eigen::Vector3d(1, 2, 4)), 1e-12);
}

TEST(Mixture, AMissingSampleUpdatesNothing) {
  auto m = mixture({[](double) { return 1.0; }, [](double) { return 3.0; }}, 0.05);
  m->step(0, one(0), true, 1);
  m->step(1, one(1.0), true, 2);
  const Eigen::VectorXd before = m->weights();
  m->step(2, one(NAN), false, 3); // the prediction for 2 is never scored
  EXPECT_EIGEN_NEAR(m->weights(), before, 0.0);
  m->step(3, one(1.0), true, 4); // scores the prediction made at 2 for 3 only
  const double eta = 1 / (2 * 4.0);
  Eigen::Vector2d w = before.array() * Eigen::Array2d(1.0, std::exp(-eta * 4.0));
  w /= w.sum();
  w = 0.95 * w.array() + 0.05 / 2;
  EXPECT_EIGEN_NEAR(m->weights(), w, 1e-12);
}

TEST(Mixture, ASleepingMemberSuffersTheMixturesLoss) {
  // Member 2 predicts nothing for t = 1: it is left out of that mean and its
  // loss there is the mixture's, (1.5 - 1)^2 with uniform weights over 0 and 3.
  auto m = mixture({[](double) { return 0.0; }, [](double) { return 3.0; },
                    [](double t) { return t == 1 ? std::nullopt : std::optional<double>(1.0); }},
                   0.0);
  const Eigen::VectorXd *first = m->step(0, one(0), true, 1);
  EXPECT_NEAR((*first)[0], 1.5, 1e-12);
  m->step(1, one(1.0), true, 2);
  const double B2 = 4.0, eta = 1 / (2 * B2);
  Eigen::Vector3d w(std::exp(-eta * 1.0), std::exp(-eta * 4.0), std::exp(-eta * 0.25));
  w /= w.sum();
  EXPECT_EIGEN_NEAR(m->weights(), w, 1e-12);
}

TEST(Mixture, FollowsASwitchOfTheBestMember) {
  // Member 0 is exact before t = 100 and 5 off after; member 1 the reverse.
  const auto truth = [](double t) { return std::sin(0.05 * t); };
  auto m = mixture({[&](double t) { return truth(t) + (t < 100 ? 0.0 : 5.0); },
                    [&](double t) { return truth(t) + (t < 100 ? 5.0 : 0.0); }},
                   0.01, true);
  double late = 0;
  for (int k = 0; k < 200; ++k) {
    const Eigen::VectorXd *p = m->step(k, one(truth(k)), true, k + 1);
    if (k >= 110)
      late += std::pow((*p)[0] - truth(k + 1), 2);
  }
  EXPECT_GT(m->weights()[1], 0.99);
  EXPECT_LT(std::sqrt(late / 90), 0.05); // the shared weight lets member 1 take over
}

// A member whose error depends on how far ahead it predicts: `off(ahead)`
// added to the truth sin(t), ahead in samples of 1 s.
class AheadScripted final : public Predictor {
public:
  explicit AheadScripted(std::function<double(double)> off) : off_(std::move(off)) {}
  int dimension() const override { return 1; }
  const Eigen::VectorXd *step(double t, const Eigen::Ref<const Eigen::VectorXd> &, bool,
                              double t_next) override {
    now_ = t;
    out_ = Eigen::VectorXd::Constant(1, std::sin(t_next) + off_(t_next - t));
    return &out_;
  }
  bool forecast(const std::vector<double> &times, Forecast &out) override {
    out.mean.resize(1, static_cast<Eigen::Index>(times.size()));
    for (std::size_t i = 0; i < times.size(); ++i)
      out.mean(0, static_cast<Eigen::Index>(i)) = std::sin(times[i]) + off_(times[i] - now_);
    out.covariance.clear();
    return true;
  }

private:
  std::function<double(double)> off_;
  double now_ = 0;
  Eigen::VectorXd out_;
};

TEST(Mixture, HorizonsKeepTheirOwnWeights) {
  // Member 0 is exact one sample ahead and 2 off three ahead; member 1 the
  // reverse. Shared weights could favour only one of them at both horizons.
  std::vector<std::unique_ptr<Predictor>> members;
  members.push_back(std::make_unique<AheadScripted>([](double a) { return a > 1.5 ? 2.0 : 0.0; }));
  members.push_back(std::make_unique<AheadScripted>([](double a) { return a > 1.5 ? 0.0 : 2.0; }));
  MixturePredictor m(std::move(members), {"near", "far"}, MixtureOptions{});
  Forecast f;
  double near_error = 0, far_error = 0;
  for (int k = 0; k < 80; ++k) {
    const Eigen::VectorXd next = *m.step(k, one(std::sin(k)), true, k + 1);
    ASSERT_TRUE(m.forecast({k + 1.0, k + 3.0}, f));
    EXPECT_EQ(f.mean(0, 0), next[0]); // one sample ahead: the step's own
    if (k >= 40) {
      near_error = std::max(near_error, std::abs(next[0] - std::sin(k + 1)));
      far_error = std::max(far_error, std::abs(f.mean(0, 1) - std::sin(k + 3)));
    }
  }
  EXPECT_GT(m.weights()[0], 0.99); // one step ahead: "near"
  EXPECT_LT(near_error, 0.05);
  EXPECT_LT(far_error, 0.05); // three ahead: "far", by its own weights
}

// A forecast that includes the next sample (h = 1) learns nothing twice: the
// step's own prediction of it is already waiting for its loss, so the h = 1
// weights after asking are bit for bit those of a mixture never asked.
TEST(Mixture, AForecastOfTheNextSampleIsNotScoredTwice) {
  const auto make = [] {
    std::vector<std::unique_ptr<Predictor>> members;
    members.push_back(std::make_unique<AheadScripted>([](double a) { return 0.3 * a; }));
    members.push_back(std::make_unique<AheadScripted>([](double a) { return -0.1 * a * a; }));
    return std::make_unique<MixturePredictor>(std::move(members),
                                              std::vector<std::string>{"a", "b"}, MixtureOptions{});
  };
  auto asked = make(), never = make();
  Forecast f, g;
  for (int k = 0; k < 30; ++k) {
    const Eigen::VectorXd z = one(std::sin(k));
    ASSERT_TRUE(asked->step(k, z, true, k + 1));
    ASSERT_TRUE(never->step(k, z, true, k + 1));
    ASSERT_TRUE(asked->forecast({k + 1.0, k + 2.0}, f));
    ASSERT_TRUE(never->forecast({k + 2.0}, g));
    EXPECT_EQ(f.mean(0, 1), g.mean(0, 0)) << k; // the h = 2 weights agree too
  }
  EXPECT_EQ(asked->weights(), never->weights());
  EXPECT_LT(never->weights()[0], 0.99); // both members still count: a loss twice shows
}

TEST(Mixture, BuiltFromSpecsWithTheirSeedsAndErrorsNamingTheMember) {
  Parameters p;
  p.set("members",
        ParameterList{as_member({"cv-kalman", "fast", {}}), as_member({"otp-ssct", "", {}})});
  auto built = predictor_registry().build({"mixture", "", p}, 3);
  ASSERT_NE(built.predictor, nullptr);
  const auto members = built.in_force.specs("members");
  ASSERT_EQ(members.size(), 2u);
  EXPECT_EQ(member_spec(members[0]).label, "fast");
  EXPECT_TRUE(members[1].has("seed")); // derived from the mixture's
  Parameters bad;
  bad.set("members",
          ParameterList{as_member({"cv-kalman", "", {}}), as_member({"kalman", "", {}})});
  try {
    predictor_registry().build({"mixture", "", bad}, 3);
    FAIL() << "an unknown member type accepted";
  } catch (const ParameterError &e) {
    EXPECT_EQ(e.key(), "members");
    EXPECT_NE(std::string(e.what()).find("member 2 (kalman)"), std::string::npos) << e.what();
  }
  Parameters none;
  none.set("members", ParameterList{});
  EXPECT_THROW(predictor_registry().build({"mixture", "", none}, 3), ParameterError);
}

TEST(Mixture, CalibratedShareLetsAFarBetterMemberRuleAlone) {
  // Member 0 is exact, member 1 off by 1 (B^2 = 1). Fixed-Share with alpha
  // keeps member 1 at alpha / 2 at least, so the mixture is off by exactly
  // alpha / 2 = 0.005 once the weights settle; with the share also
  // calibrated, the candidate without sharing has the least loss and the
  // mixture's error vanishes.
  for (const bool calibrate_share : {false, true}) {
    std::vector<std::unique_ptr<Predictor>> members;
    members.push_back(std::make_unique<AheadScripted>([](double) { return 0.0; }));
    members.push_back(std::make_unique<AheadScripted>([](double) { return 1.0; }));
    MixtureOptions o;
    o.rule = MixtureOptions::Rule::fixed_share;
    o.calibrate_share = calibrate_share;
    MixturePredictor m(std::move(members), {"exact", "off"}, o);
    double error = 0;
    for (int k = 0; k < 200; ++k) {
      const Eigen::VectorXd next = *m.step(k, one(std::sin(k)), true, k + 1);
      if (k >= 150)
        error = std::max(error, std::abs(next[0] - std::sin(k + 1)));
    }
    if (calibrate_share)
      EXPECT_LT(error, 1e-12);
    else
      EXPECT_NEAR(error, o.share / 2, 1e-6);
  }
}

namespace {

// A member predicting a constant with a stated variance, now and at every horizon.
class Stated final : public Predictor {
public:
  Stated(double mean, double variance)
      : mean_(Eigen::VectorXd::Constant(1, mean)),
        variance_(Eigen::MatrixXd::Constant(1, 1, variance)) {}
  int dimension() const override { return 1; }
  const Eigen::VectorXd *step(double, const Eigen::Ref<const Eigen::VectorXd> &, bool,
                              double) override {
    return &mean_;
  }
  const Eigen::MatrixXd *covariance() const override { return &variance_; }
  bool forecast(const std::vector<double> &times, Forecast &out) override {
    out.mean = Eigen::MatrixXd::Constant(1, static_cast<Eigen::Index>(times.size()), mean_[0]);
    out.covariance.assign(times.size(), 4 * variance_); // a wider forecast
    return true;
  }

private:
  Eigen::VectorXd mean_;
  Eigen::MatrixXd variance_;
};

} // namespace

// The mixture's variance is the law of total variance over its members:
// sum w_i (var_i + (mean_i - mean)^2), with uniform weights before any score.
TEST(Mixture, ItsCovarianceIsTheLawOfTotalVariance) {
  std::vector<std::unique_ptr<Predictor>> members;
  members.push_back(std::make_unique<Stated>(1.0, 0.5));
  members.push_back(std::make_unique<Stated>(2.0, 1.0));
  members.push_back(std::make_unique<Stated>(6.0, 2.0));
  MixtureOptions o;
  o.share = 0.1;
  MixturePredictor m(std::move(members), {"a", "b", "c"}, o);
  const Eigen::VectorXd *next = m.step(0, one(0), true, 1);
  ASSERT_NE(next, nullptr);
  EXPECT_NEAR((*next)[0], 3.0, 1e-12);
  ASSERT_NE(m.covariance(), nullptr);
  // (0.5 + 1 + 2) / 3 + ((1 - 3)^2 + (2 - 3)^2 + (6 - 3)^2) / 3 = 3.5 / 3 + 14 / 3
  EXPECT_NEAR((*m.covariance())(0, 0), 17.5 / 3, 1e-12);
  // After one score the weights move; the law holds with them.
  m.step(1, one(2.0), true, 2);
  const Eigen::Vector3d w = m.weights();
  const Eigen::Vector3d mu(1, 2, 6), var(0.5, 1, 2);
  const double mean = w.dot(mu);
  EXPECT_NEAR((*m.covariance())(0, 0), w.dot(var) + w.dot((mu.array() - mean).square().matrix()),
              1e-12);
  // A forecast mixes the members' forecast covariances (4 var) the same way.
  Forecast f;
  ASSERT_TRUE(m.forecast({3.0}, f));
  ASSERT_EQ(f.covariance.size(), 1u);
  const double fmean = f.mean(0, 0);
  // Horizon 2 keeps its own weights, uniform until one of its forecasts is scored.
  double expected = 0;
  for (int i = 0; i < 3; ++i)
    expected += (4 * var[i] + (mu[i] - fmean) * (mu[i] - fmean)) / 3;
  EXPECT_NEAR(fmean, 3.0, 1e-12);
  EXPECT_NEAR(f.covariance[0](0, 0), expected, 1e-12);
}

namespace {
std::unique_ptr<MixturePredictor> aggregate(std::vector<double> constants,
                                            MixtureOptions::Rule rule) {
  std::vector<std::unique_ptr<Predictor>> members;
  std::vector<std::string> labels;
  for (double c : constants) {
    members.push_back(std::make_unique<Stated>(c, 1.0));
    labels.push_back(std::to_string(c));
  }
  MixtureOptions o;
  o.rule = rule;
  return std::make_unique<MixturePredictor>(std::move(members), labels, o);
}
} // namespace

TEST(Mixture, BoaUpdatesByTheGradientTrickByHand) {
  // Members 1 and 4, truth 2 at t = 1: p = 2.5, g = 2 (p - z) = 1, regrets
  // r = g (p - p_i) = 1.5 and -1.5; BOA: eta^-2 = 2.2 r^2 = 4.95, regularised
  // regret r - r^2 / sqrt(4.95), w_i ~ eta_i exp(eta_i R_i).
  auto m = aggregate({1, 4}, MixtureOptions::Rule::boa);
  EXPECT_NEAR((*m->step(0, one(0), true, 1))[0], 2.5, 1e-12);
  const Eigen::VectorXd *next = m->step(1, one(2), true, 2);
  const double e2 = 2.2 * 1.5 * 1.5, root = std::sqrt(e2);
  const double R0 = 1.5 - 2.25 / root, R1 = -1.5 - 2.25 / root;
  const double w0 = std::exp(R0 / root), w1 = std::exp(R1 / root); // equal eta
  EXPECT_NEAR(m->weights()[0], w0 / (w0 + w1), 1e-12);
  EXPECT_NEAR((*next)[0], (w0 * 1 + w1 * 4) / (w0 + w1), 1e-12);
}

TEST(Mixture, MlPolyUpdatesByHand) {
  // The same outcome: R = (1.5, -1.5), B = 2.25, eta_i^-1 = 0 + r^2 + B = 4.5:
  // w ~ eta max(R, 0) puts all weight on member 1.
  auto m = aggregate({1, 4}, MixtureOptions::Rule::ml_poly);
  m->step(0, one(0), true, 1);
  const Eigen::VectorXd *next = m->step(1, one(2), true, 2);
  EXPECT_NEAR(m->weights()[0], 1.0, 1e-12);
  EXPECT_NEAR((*next)[0], 1.0, 1e-12);
}

TEST(Mixture, BoaConvexCombinationBeatsEveryMember) {
  // Members 1 off either way: each alone errs by 1 at every sample; the
  // half-half combination is exact, and BOA finds it (Fixed-Share's
  // weights go to one member or the other, no better than it).
  for (auto rule : {MixtureOptions::Rule::boa, MixtureOptions::Rule::ml_poly}) {
    auto m = aggregate({-1, 1}, rule);
    double late = 0;
    for (int k = 0; k < 400; ++k) {
      const Eigen::VectorXd next = *m->step(k, one(0), true, k + 1);
      if (k >= 300)
        late += next[0] * next[0];
    }
    EXPECT_LT(std::sqrt(late / 100), 0.05)
        << (rule == MixtureOptions::Rule::boa ? "boa" : "ml-poly");
  }
}

TEST(Mixture, LateMeasurementsTeachTheWeights) {
  // Every measurement arrives a sample late: the weights learn from the
  // inserts as from on-time samples, and the exact member takes over.
  auto m = aggregate({0, 3}, MixtureOptions::Rule::boa);
  RunInfo info;
  info.horizons = {1};
  info.late_samples = 1;
  m->prepare(info);
  for (int k = 0; k < 200; ++k) {
    if (k > 0)
      m->insert(k - 1, one(0));
    m->step(k, one(0), false, k + 1);
  }
  EXPECT_GT(m->weights()[0], 0.99);
}

TEST(Mixture, DefaultMembersAreTheAnaloguesTheImmWithThreeAxesAndTheFilters) {
  auto three = predictor_registry().build({"mixture", "", {}}, 3);
  three.predictor->prepare(RunInfo{});
  EXPECT_EQ(three.predictor->component_labels(),
            (std::vector<std::string>{"analog", "analog-position", "imm", "otp-ssct-robust",
                                      "cv-kalman", "singer"}));
  // One axis (Lorenz x): no IMM, which needs x, y and z.
  auto one = predictor_registry().build({"mixture", "", {}}, 1);
  one.predictor->prepare(RunInfo{});
  EXPECT_EQ(one.predictor->component_labels(),
            (std::vector<std::string>{"analog", "analog-position", "otp-ssct-robust", "cv-kalman",
                                      "singer"}));
  const auto members = three.in_force.specs("members");
  ASSERT_EQ(members.size(), 6u);
  EXPECT_EQ(member_spec(members[1]).parameters.text("invariance", ""), "position");
}
