// The search (NLopt over the runs of the training seeds) and the test of
// its result on the test seeds.
#include "chaostrack/scenarios/run/tuning.hpp"

#include "chaostrack/predictor/factory.hpp"
#include "chaostrack/scenarios/run/runner.hpp"

#include <fmt/format.h>
#include <nlopt.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <set>
#include <stdexcept>

namespace chaostrack::scenarios {
namespace {
constexpr double kFailed = std::numeric_limits<double>::infinity();

bool recorded(const Scenario &s) { return std::holds_alternative<CsvSource>(s.source); }

nlopt::algorithm algorithm_of(const std::string &name) {
  static const std::map<std::string, nlopt::algorithm> known{
      {"bobyqa", nlopt::LN_BOBYQA},   {"neldermead", nlopt::LN_NELDERMEAD},
      {"sbplx", nlopt::LN_SBPLX},     {"cobyla", nlopt::LN_COBYLA},
      {"direct", nlopt::GN_DIRECT_L}, {"crs", nlopt::GN_CRS2_LM}};
  const auto it = known.find(name);
  if (it == known.end())
    throw std::invalid_argument(fmt::format(
        "unknown algorithm '{}'; known: bobyqa, neldermead, sbplx, cobyla, direct, crs", name));
  return it->second;
}

// The term's value in a run of the one tuned predictor; nullopt: not scored.
std::optional<double> term_value(const RunResult &r, const ObjectiveTerm &term) {
  const auto &p = r.predictors.front();
  const auto h = std::find_if(p.horizons.begin(), p.horizons.end(),
                              [&](const HorizonRun &x) { return x.horizon == term.horizon; });
  if (h == p.horizons.end())
    return std::nullopt;
  if (term.metric == "rmse_3d" || term.metric == "max_error_3d" || term.metric == "mae") {
    const auto &t = h->against_truth;
    if (t.scored == 0)
      return std::nullopt;
    if (term.metric == "mae") {
      double sum = 0;
      for (const auto &a : t.axes)
        sum += a.mae;
      return sum / static_cast<double>(std::max<std::size_t>(t.axes.size(), 1));
    }
    return term.metric == "rmse_3d" ? t.rmse_3d : t.max_error_3d;
  }
  if (!h->consistency || h->consistency->scored == 0)
    return std::nullopt;
  if (term.metric == "log_score")
    return -h->consistency->log_density;
  return std::abs(h->consistency->coverage_95 - 0.95); // coverage_error
}

} // namespace

void TuneSettings::validate() const {
  if (params.empty())
    throw std::invalid_argument("name the parameters to tune (--params a,b,c)");
  if (std::set<std::string>(params.begin(), params.end()).size() != params.size())
    throw std::invalid_argument("a parameter is named twice in --params");
  if (budget < 1)
    throw std::invalid_argument(fmt::format("the budget must be >= 1 evaluations, got {}", budget));
  if (!(xtol_rel > 0))
    throw std::invalid_argument(fmt::format("xtol_rel must be > 0, got {}", xtol_rel));
  if (!(split > 0 && split < 1))
    throw std::invalid_argument(fmt::format("the split must be in (0, 1), got {}", split));
  if (vary != "noise" && vary != "all")
    throw std::invalid_argument(fmt::format("vary must be noise or all, got '{}'", vary));
  algorithm_of(algorithm);
  if (train_seeds.empty() || test_seeds.empty())
    throw std::invalid_argument("the training and the test seeds must not be empty");
  const std::set<std::uint64_t> train(train_seeds.begin(), train_seeds.end());
  for (auto s : test_seeds)
    if (train.count(s))
      throw std::invalid_argument(
          fmt::format("seed {} is both a training and a test seed: they must be disjoint", s));
  for (const auto &[key, b] : bounds) {
    if (std::find(params.begin(), params.end(), key) == params.end())
      throw std::invalid_argument(fmt::format("--bounds {}: not among the tuned parameters", key));
    if (!(b.first < b.second) || !std::isfinite(b.first) || !std::isfinite(b.second))
      throw std::invalid_argument(
          fmt::format("--bounds {}={}:{}: an empty or inverted range", key, b.first, b.second));
  }
}

namespace {

// The search space of each parameter: the declared range, narrowed, and
// finite (a hundredfold either side of the start where the range is open).
std::vector<TunedParameter> search_space(const TuneSettings &t) {
  const auto &type = predictor::predictor_registry().at(t.predictor.type);
  const auto built = predictor::predictor_registry().build(t.predictor, 3);
  std::vector<TunedParameter> out;
  for (const auto &key : t.params) {
    const auto info = std::find_if(type.parameters.begin(), type.parameters.end(),
                                   [&](const predictor::ParameterInfo &i) { return i.key == key; });
    const bool declared = info != type.parameters.end();
    if (!declared && type.passthrough_prefix.empty() && !t.predictor.parameters.has(key)) {
      std::string keys;
      for (const auto &i : type.parameters)
        keys += (keys.empty() ? "" : ", ") + i.key;
      throw std::invalid_argument(
          fmt::format("{} has no parameter '{}'; its parameters: {}", t.predictor.type, key, keys));
    }
    // "any": a registered type's own key, tuned where its value is a number.
    if (declared && info->kind != predictor::ParameterKind::number &&
        info->kind != predictor::ParameterKind::integer &&
        info->kind != predictor::ParameterKind::any)
      throw std::invalid_argument(fmt::format("{}'s '{}' is a {}, not a number: it cannot be tuned",
                                              t.predictor.type, key, to_string(info->kind)));
    TunedParameter p;
    p.key = key;
    const auto &in_force = built.in_force;
    const auto *v = in_force.has(key) ? std::get_if<double>(&in_force.values().at(key)) : nullptr;
    const auto *list =
        in_force.has(key) ? std::get_if<std::vector<double>>(&in_force.values().at(key)) : nullptr;
    if (!v && !(list && !list->empty()))
      throw std::invalid_argument(
          fmt::format("{}'s '{}' has no numeric value to start from: give one in --predictor",
                      t.predictor.type, key));
    p.start = v ? *v : list->front();
    const predictor::Range range = declared ? info->range : predictor::Range::any();
    const double scale = p.start != 0 ? std::abs(p.start) : 1.0;
    p.lo = std::max(range.min, p.start > 0 ? p.start / 100 : p.start - 100 * scale);
    p.hi = std::min(range.max, p.start > 0 ? p.start * 100 : p.start + 100 * scale);
    if (range.min_open && p.lo <= range.min)
      p.lo = range.min + 1e-6 * scale;
    if (const auto b = t.bounds.find(key); b != t.bounds.end()) {
      if (!range.contains(b->second.first) || !range.contains(b->second.second))
        throw std::invalid_argument(fmt::format("--bounds {}={:g}:{:g} leaves its range {}", key,
                                                b->second.first, b->second.second,
                                                range.describe()));
      p.lo = b->second.first;
      p.hi = b->second.second;
    }
    if (!(p.lo < p.hi))
      throw std::invalid_argument(fmt::format("{}: an empty range [{:g}, {:g}]", key, p.lo, p.hi));
    p.start = std::clamp(p.start, p.lo, p.hi);
    p.log_scale = p.lo > 0; // a positive scale: searched in log space
    out.push_back(p);
  }
  return out;
}

predictor::PredictorSpec with_values(const predictor::PredictorSpec &spec,
                                     const std::vector<TunedParameter> &params,
                                     const std::vector<double> &values,
                                     const predictor::PredictorRegistry &registry) {
  predictor::PredictorSpec s = spec;
  const auto &type = registry.at(spec.type);
  for (std::size_t i = 0; i < params.size(); ++i) {
    double v = values[i];
    const auto info = std::find_if(type.parameters.begin(), type.parameters.end(),
                                   [&](const auto &x) { return x.key == params[i].key; });
    if (info != type.parameters.end() && info->kind == predictor::ParameterKind::integer)
      v = std::round(v);
    s.parameters.set(params[i].key, v);
  }
  return s;
}

// The objective of `spec` on one seed (or the track): the weighted terms.
double objective_of(const Scenario &base, const predictor::PredictorSpec &spec,
                    const std::vector<ObjectiveTerm> &terms, std::optional<std::uint64_t> seed,
                    std::optional<int> samples, int scored_from, double *rmse,
                    const FlightVariation *vary) {
  Scenario s = vary && seed ? vary_flight(base, *vary, *seed) : base;
  s.predictors = {spec};
  s.expect.clear();
  s.metrics.options.warmup = std::max(s.metrics.options.warmup, scored_from);
  RunOptions o;
  o.seed = seed;
  o.max_samples = samples;
  const RunResult r = run_scenario(s, o);
  if (!r.predictors.front().unscored.empty())
    throw std::runtime_error(r.predictors.front().unscored);
  double total = 0;
  for (const auto &term : terms) {
    const auto v = term_value(r, term);
    if (!v || !std::isfinite(*v))
      throw std::invalid_argument(
          fmt::format("the run does not score {} at horizon {}{}", term.metric, term.horizon,
                      term.metric == "log_score" || term.metric == "coverage_error"
                          ? " (it needs a covariance: stated, or calibrated)"
                          : ""));
    total += term.weight * *v;
  }
  if (rmse) {
    ObjectiveTerm first{1, "rmse_3d", terms.front().horizon};
    *rmse = term_value(r, first).value_or(kFailed);
  }
  return total;
}

// A parameter the run overrides does nothing: tuning it would report noise
// as a fit. A short run (at most 40 samples) of the given settings says
// which parameters it left unused; naming one to tune is refused.
void refuse_unused(const Scenario &base, const TuneSettings &settings,
                   std::optional<std::uint64_t> seed) {
  Scenario s = base;
  s.predictors = {settings.predictor};
  s.expect.clear();
  s.allow_unscored = true;
  RunOptions o;
  o.seed = seed;
  o.max_samples = 40;
  const RunResult r = run_scenario(s, o);
  for (const auto &[key, why] : r.predictors.front().unused)
    if (std::find(settings.params.begin(), settings.params.end(), key) != settings.params.end())
      throw std::invalid_argument(fmt::format(
          "{}: {} cannot be tuned on {}: it is unused there ({}); tune the others, or let the "
          "sensor state no covariance (radar covariance: false)",
          r.predictors.front().name, key, base.name, why));
}

// The test: both settings on the test seeds, or the rest of the track.
void test_settings(TuneReport &report, const TuneSettings &settings, const Scenario &base,
                   const std::vector<ObjectiveTerm> &terms, int test_from) {
  const FlightVariation *flights = settings.vary == "all" ? &settings.variation : nullptr;
  const std::vector<std::optional<std::uint64_t>> test =
      report.recorded ? std::vector<std::optional<std::uint64_t>>{std::nullopt}
                      : std::vector<std::optional<std::uint64_t>>(settings.test_seeds.begin(),
                                                                  settings.test_seeds.end());
  if (!report.recorded)
    report.test_seeds = settings.test_seeds;
  const std::size_t m = test.size();
  report.test_objective_given.assign(m, kFailed);
  report.test_objective_tuned.assign(m, kFailed);
  report.test_rmse_given.assign(m, kFailed);
  report.test_rmse_tuned.assign(m, kFailed);
  tbb::parallel_for(std::size_t{0}, 2 * m, [&](std::size_t j) {
    const std::size_t i = j % m;
    const bool tuned = j >= m;
    try {
      (tuned ? report.test_objective_tuned : report.test_objective_given)[i] =
          objective_of(base, tuned ? report.tuned : report.given, terms, test[i],
                       report.recorded ? std::nullopt : settings.max_samples, test_from,
                       &(tuned ? report.test_rmse_tuned : report.test_rmse_given)[i], flights);
    } catch (const std::exception &) {
      // stays +inf: said in the verdict
    }
  });
  judge_tuned(report);
}

} // namespace

void judge_tuned(TuneReport &report) {
  const auto positive = [](const std::vector<double> &v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x) && x > 0; });
  };
  const auto finite = [](const std::vector<double> &v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  };
  report.objective_test.reset();
  report.seed_test.reset();
  if (report.recorded) {
    report.verdict = "one track: no seeds to test on (the rest of the track, one number each)";
  } else if (!finite(report.test_objective_given) || !finite(report.test_objective_tuned)) {
    report.verdict = "a test run failed: no seed test";
  } else {
    // The verdict is on the objective tuned; the RMSE's test stands beside it.
    report.objective_test =
        metrics::sign_test(report.test_objective_tuned, report.test_objective_given);
    report.verdict = metrics::sign_verdict(*report.objective_test);
    if (positive(report.test_rmse_given) && positive(report.test_rmse_tuned))
      report.seed_test = metrics::seed_test(report.test_rmse_tuned, report.test_rmse_given);
  }
}

TuneReport tune(const Scenario &scenario, const TuneSettings &settings,
                const std::function<void(const TuneEvaluation &, std::size_t)> &progress) {
  settings.validate();
  const auto begin = std::chrono::steady_clock::now();
  const auto &registry = predictor::predictor_registry();
  registry.at(settings.predictor.type); // unknown type: its message
  // The run's own sample grid: the interval a horizon in seconds needs.
  const Series series = make_series(scenario);
  if (series.size() < 2)
    throw std::invalid_argument("the scenario has fewer than two samples: nothing to tune on");
  const auto terms = parse_objective(settings.objective, series.t[1] - series.t[0]);
  TuneReport report;
  report.scenario = scenario.name;
  report.algorithm = settings.algorithm;
  report.objective = settings.objective;
  report.recorded = recorded(scenario);
  if (settings.vary == "all" && report.recorded)
    throw std::invalid_argument("--vary all: a recorded track is split into training and test "
                                "parts, not varied per seed; give no --vary");
  if (settings.vary == "all" && what_varies(scenario, settings.variation).empty())
    throw std::invalid_argument(
        fmt::format("--vary all varies no flight of {} with these spreads", scenario.name));
  report.varied = report.recorded
                      ? "the first part of one recording, tested on the rest"
                      : varied_in_words(scenario, settings.variation, settings.vary == "all");
  report.given = settings.predictor;
  report.parameters = search_space(settings);

  Scenario base = scenario;
  base.outputs = {};
  base.outputs.plots = base.outputs.video = false;
  std::set<int> horizons(base.metrics.horizons.begin(), base.metrics.horizons.end());
  for (const auto &t : terms)
    horizons.insert(t.horizon);
  base.metrics.horizons.assign(horizons.begin(), horizons.end());
  base.metrics.horizons_s.clear();
  // A recorded track trains on its first part and is tested on the rest.
  std::optional<int> train_samples = settings.max_samples;
  int test_from = 0;
  if (report.recorded) {
    const int n = static_cast<int>(series.size());
    train_samples = static_cast<int>(std::floor(settings.split * n));
    test_from = *train_samples;
  }
  const std::vector<std::optional<std::uint64_t>> train =
      report.recorded ? std::vector<std::optional<std::uint64_t>>{std::nullopt}
                      : std::vector<std::optional<std::uint64_t>>(settings.train_seeds.begin(),
                                                                  settings.train_seeds.end());
  refuse_unused(base, settings, train.front());
  const FlightVariation *flights = settings.vary == "all" ? &settings.variation : nullptr;

  const auto evaluate = [&](const std::vector<double> &values) {
    TuneEvaluation e;
    e.values = values;
    const auto t0 = std::chrono::steady_clock::now();
    const auto spec = with_values(settings.predictor, report.parameters, values, registry);
    e.per_seed.assign(train.size(), kFailed);
    std::vector<std::string> failures(train.size());
    std::vector<std::exception_ptr> bad_input(train.size());
    tbb::parallel_for(std::size_t{0}, train.size(), [&](std::size_t i) {
      try {
        e.per_seed[i] =
            objective_of(base, spec, terms, train[i], train_samples, 0, nullptr, flights);
      } catch (const std::invalid_argument &) {
        bad_input[i] = std::current_exception();
      } catch (const std::exception &x) {
        failures[i] = x.what();
      }
    });
    for (const auto &b : bad_input)
      if (b && report.evaluations.empty())
        std::rethrow_exception(b); // the first evaluation: the setup is wrong
    double sum = 0;
    for (std::size_t i = 0; i < train.size(); ++i) {
      sum += e.per_seed[i];
      if (e.failure.empty() && !failures[i].empty())
        e.failure = failures[i];
      if (e.failure.empty() && bad_input[i])
        e.failure = "a parameter value the predictor refuses";
    }
    e.objective = std::isfinite(sum) ? sum / static_cast<double>(train.size()) : kFailed;
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report.evaluations.push_back(e);
    if (progress)
      progress(report.evaluations.back(), report.evaluations.size());
    return e.objective;
  };

  // The search, in log space for positive scales. No exception crosses
  // NLopt's C callback: it is kept, the search stopped, and rethrown here.
  const std::size_t n = report.parameters.size();
  nlopt::opt opt(algorithm_of(settings.algorithm), static_cast<unsigned>(n));
  if (n == 1 && settings.algorithm == "bobyqa")
    opt = nlopt::opt(nlopt::LN_SBPLX, 1); // BOBYQA needs two variables or more
  std::vector<double> lo(n), hi(n), x(n), step(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto &p = report.parameters[i];
    lo[i] = p.log_scale ? std::log(p.lo) : p.lo;
    hi[i] = p.log_scale ? std::log(p.hi) : p.hi;
    x[i] = p.log_scale ? std::log(p.start) : p.start;
    step[i] = (hi[i] - lo[i]) / 8;
  }
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_initial_step(step);
  opt.set_maxeval(settings.budget);
  opt.set_xtol_rel(settings.xtol_rel);
  struct Context {
    const std::vector<TunedParameter> *params;
    std::function<double(const std::vector<double> &)> f;
    std::exception_ptr error;
    nlopt::opt *opt;
  } context{&report.parameters, [&](const std::vector<double> &values) { return evaluate(values); },
            nullptr, &opt};
  opt.set_min_objective(
      [](const std::vector<double> &z, std::vector<double> &, void *data) -> double {
        auto *c = static_cast<Context *>(data);
        try {
          std::vector<double> values(z.size());
          for (std::size_t i = 0; i < z.size(); ++i)
            values[i] = (*c->params)[i].log_scale ? std::exp(z[i]) : z[i];
          const double v = c->f(values);
          return std::isfinite(v) ? v : 1e300;
        } catch (...) {
          c->error = std::current_exception();
          c->opt->force_stop();
          return 1e300;
        }
      },
      &context);
  double best = 0;
  nlopt::result result = nlopt::FAILURE;
  try {
    result = opt.optimize(x, best);
  } catch (const nlopt::forced_stop &) {
    result = nlopt::FORCED_STOP;
  } catch (const nlopt::roundoff_limited &) {
    result = nlopt::ROUNDOFF_LIMITED;
  }
  if (context.error)
    std::rethrow_exception(context.error);
  report.stop_reason = result == nlopt::MAXEVAL_REACHED    ? "the budget of evaluations"
                       : result == nlopt::XTOL_REACHED     ? "the step tolerance (xtol_rel)"
                       : result == nlopt::FTOL_REACHED     ? "the objective tolerance"
                       : result == nlopt::ROUNDOFF_LIMITED ? "round-off"
                       : result == nlopt::SUCCESS
                           ? "convergence"
                           : fmt::format("NLopt result {}", static_cast<int>(result));
  const auto best_it = std::min_element(
      report.evaluations.begin(), report.evaluations.end(),
      [](const TuneEvaluation &a, const TuneEvaluation &b) { return a.objective < b.objective; });
  report.best = static_cast<std::size_t>(best_it - report.evaluations.begin());
  if (!std::isfinite(best_it->objective))
    throw std::runtime_error(
        fmt::format("every evaluation failed; the first: {}", report.evaluations.front().failure));
  for (std::size_t i = 0; i < n; ++i)
    report.parameters[i].tuned = best_it->values[i];
  report.tuned = with_values(settings.predictor, report.parameters, best_it->values, registry);

  if (settings.test)
    test_settings(report, settings, base, terms, test_from);
  else
    report.verdict = "not tested: the run it was tuned for scores it";
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return report;
}

} // namespace chaostrack::scenarios
