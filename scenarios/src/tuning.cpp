#include "chaostrack/scenarios/tuning.hpp"

#include "chaostrack/predictor/factory.hpp"
#include "chaostrack/scenarios/runner.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <nlopt.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <limits>
#include <mutex>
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

std::string seed_list_text(const std::vector<std::uint64_t> &s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    std::size_t j = i;
    while (j + 1 < s.size() && s[j + 1] == s[j] + 1)
      ++j;
    out += (out.empty() ? "" : ",") +
           (j > i ? fmt::format("{}-{}", s[i], s[j]) : fmt::format("{}", s[i]));
    i = j;
  }
  return out;
}

std::vector<std::uint64_t> parse_seed_list(const std::string &text) {
  std::vector<std::uint64_t> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    const auto dash = item.find('-', 1);
    const auto whole = [&](const std::string &s) {
      std::size_t used = 0;
      unsigned long long v = 0;
      try {
        v = std::stoull(s, &used);
      } catch (const std::exception &) {
        used = 0;
      }
      if (s.empty() || used != s.size() || s[0] == '-' || v > predictor::kMaxSeed)
        throw std::invalid_argument(
            fmt::format("'{}' is not a seed or a range of seeds (e.g. 1-10)", item));
      return static_cast<std::uint64_t>(v);
    };
    const std::uint64_t a = whole(item.substr(0, dash));
    const std::uint64_t b = dash == std::string::npos ? a : whole(item.substr(dash + 1));
    if (b < a || b - a > 100000)
      throw std::invalid_argument(fmt::format("'{}' is an empty or inverted range", item));
    for (std::uint64_t s = a; s <= b; ++s)
      out.push_back(s);
    start = end + 1;
  }
  return out;
}

const std::vector<std::pair<std::string, std::string>> &objective_metrics() {
  static const std::vector<std::pair<std::string, std::string>> list{
      {"rmse_3d", "3-D RMSE against the truth (m)"},
      {"max_error_3d", "largest 3-D error (m)"},
      {"mae", "mean absolute error, the mean over the axes (m)"},
      {"log_score", "minus the mean log density of the truth under the stated covariance"},
      {"coverage_error", "|coverage of the 95 % region - 0.95|"}};
  return list;
}

std::vector<ObjectiveTerm> parse_objective(const std::string &text, double interval) {
  std::vector<ObjectiveTerm> terms;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto end = std::min(text.find('+', start), text.size());
    const std::string item = text.substr(start, end - start);
    ObjectiveTerm term;
    std::string rest = item;
    if (const auto star = rest.find('*'); star != std::string::npos) {
      char *stop = nullptr;
      term.weight = std::strtod(rest.substr(0, star).c_str(), &stop);
      if (star == 0 || *stop != '\0' || !std::isfinite(term.weight) || term.weight <= 0)
        throw std::invalid_argument(
            fmt::format("objective '{}': the weight in '{}' must be a number > 0", text, item));
      rest = rest.substr(star + 1);
    }
    const auto at = rest.find('@');
    term.metric = rest.substr(0, at);
    bool known = false;
    for (const auto &[name, what] : objective_metrics())
      known = known || name == term.metric;
    if (!known) {
      std::string names;
      for (const auto &[name, what] : objective_metrics())
        names += (names.empty() ? "" : ", ") + name;
      throw std::invalid_argument(
          fmt::format("objective '{}': unknown metric '{}'; known: {}", text, term.metric, names));
    }
    if (at != std::string::npos) {
      std::string h = rest.substr(at + 1);
      const bool seconds = !h.empty() && h.back() == 's';
      if (seconds)
        h.pop_back();
      char *stop = nullptr;
      const double v = std::strtod(h.c_str(), &stop);
      const double samples = seconds ? v / interval : v;
      if (h.empty() || *stop != '\0' || !(samples >= 1) ||
          std::abs(samples - std::round(samples)) > 1e-9 * samples)
        throw std::invalid_argument(fmt::format(
            "objective '{}': the horizon in '{}' must be a whole number of samples >= 1 "
            "(or of {:g} s intervals, with 's')",
            text, item, interval));
      term.horizon = static_cast<int>(std::lround(samples));
    }
    terms.push_back(term);
    start = end + 1;
  }
  return terms;
}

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
                    std::optional<int> samples, int scored_from, double *rmse) {
  Scenario s = base;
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

} // namespace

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
  std::optional<int> train_samples;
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
        e.per_seed[i] = objective_of(base, spec, terms, train[i], train_samples, 0, nullptr);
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

  // The test: both settings on the test seeds, or the rest of the track.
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
          objective_of(base, tuned ? report.tuned : report.given, terms, test[i], std::nullopt,
                       test_from, &(tuned ? report.test_rmse_tuned : report.test_rmse_given)[i]);
    } catch (const std::exception &) {
      // stays +inf: said in the verdict
    }
  });
  const bool all = std::all_of(report.test_rmse_given.begin(), report.test_rmse_given.end(),
                               [](double v) { return std::isfinite(v) && v > 0; }) &&
                   std::all_of(report.test_rmse_tuned.begin(), report.test_rmse_tuned.end(),
                               [](double v) { return std::isfinite(v) && v > 0; });
  if (report.recorded)
    report.verdict = "one track: no seeds to test on (the rest of the track, one number each)";
  else if (!all)
    report.verdict = "a test run failed: no seed test";
  else if ((report.seed_test = metrics::seed_test(report.test_rmse_tuned, report.test_rmse_given)))
    report.verdict = metrics::seed_verdict(*report.seed_test);
  else
    report.verdict = "too few seeds to tell";
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return report;
}

namespace {
double mean(const std::vector<double> &v) {
  double s = 0;
  for (double x : v)
    s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
} // namespace

std::string tuned_yaml(const TuneReport &r, const TuneSettings &t) {
  std::string out =
      fmt::format("# Tuned by chaostrack tune on {} ({} evaluations, {}; stopped by {}).\n",
                  r.scenario, r.evaluations.size(), r.algorithm, r.stop_reason);
  out += fmt::format("# Objective: {}, the mean over ", r.objective);
  out += r.recorded ? fmt::format("the first {:g} % of the track.\n", 100 * t.split)
                    : fmt::format("training seeds {}.\n", seed_list_text(t.train_seeds));
  for (const auto &p : r.parameters)
    out += fmt::format("#   {}: {:.6g} (given {:.6g}; searched [{:.6g}, {:.6g}]{})\n", p.key,
                       p.tuned, p.start, p.lo, p.hi, p.log_scale ? " in log space" : "");
  out += fmt::format("# Test ({}): objective {:.6g} tuned, {:.6g} given; {}.\n",
                     r.recorded ? "the rest of the track" : "seeds " + seed_list_text(r.test_seeds),
                     mean(r.test_objective_tuned), mean(r.test_objective_given), r.verdict);
  out += "- " + predictor_yaml(r.tuned) + "\n";
  return out;
}

std::string tune_json(const TuneReport &r, const TuneSettings &t) {
  using nlohmann::json;
  json j;
  j["schema"] = "chaostrack.tune/1";
  j["scenario"] = r.scenario;
  j["predictor"] = r.given.type;
  j["objective"] = r.objective;
  j["algorithm"] = r.algorithm;
  j["budget"] = t.budget;
  j["stop"] = r.stop_reason;
  j["seconds"] = r.seconds;
  if (r.recorded)
    j["split"] = t.split;
  else {
    j["train_seeds"] = t.train_seeds;
    j["test_seeds"] = t.test_seeds;
  }
  for (const auto &p : r.parameters)
    j["parameters"].push_back({{"key", p.key},
                               {"lo", p.lo},
                               {"hi", p.hi},
                               {"log_scale", p.log_scale},
                               {"given", p.start},
                               {"tuned", p.tuned}});
  const auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  for (const auto &e : r.evaluations) {
    json x{{"values", e.values}, {"objective", number(e.objective)}, {"seconds", e.seconds}};
    for (double v : e.per_seed)
      x["per_seed"].push_back(number(v));
    if (!e.failure.empty())
      x["failure"] = e.failure;
    j["evaluations"].push_back(x);
  }
  j["best"] = r.best;
  json test{{"verdict", r.verdict}};
  const auto numbers = [&](const std::vector<double> &v) {
    json a = json::array();
    for (double x : v)
      a.push_back(number(x));
    return a;
  };
  test["objective_given"] = numbers(r.test_objective_given);
  test["objective_tuned"] = numbers(r.test_objective_tuned);
  test["rmse_3d_given"] = numbers(r.test_rmse_given);
  test["rmse_3d_tuned"] = numbers(r.test_rmse_tuned);
  if (r.seed_test) {
    const auto &s = *r.seed_test;
    test["seed_test"] = {{"seeds", s.seeds},
                         {"rmse_ratio", s.rmse_ratio},
                         {"ratio_interval_95", {s.ratio_lower, s.ratio_upper}},
                         {"t_p_value", s.t_p_value},
                         {"wilcoxon_p_value", s.wilcoxon_p_value}};
  }
  j["test"] = test;
  return j.dump(2) + "\n";
}

namespace {

// FNV-1a, 64 bits: a cache file's name from its key (the key itself is kept
// in the file and compared, so a collision only costs a tuning).
std::uint64_t fnv1a(const std::string &text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text)
    h = (h ^ c) * 1099511628211ULL;
  return h;
}

// Only where asked: the key holds what defines the result but not
// chaostrack's own code, so a cache kept across versions could hold stale
// values.
std::filesystem::path tune_cache_directory() {
  if (const char *d = std::getenv("CHAOSTRACK_TUNE_CACHE"); d && *d)
    return d;
  return {};
}

std::mutex cache_mutex;
std::map<std::string, std::pair<std::string, std::string>> &memory_cache() {
  static std::map<std::string, std::pair<std::string, std::string>> held; // key -> spec, record
  return held;
}

} // namespace

predictor::PredictorSpec tune_for_run(const Scenario &scenario,
                                      const predictor::PredictorSpec &spec,
                                      std::uint64_t scored_seed, std::string &record) {
  const auto &request = *spec.tune;
  if (recorded(scenario))
    throw std::invalid_argument(fmt::format(
        "predictor {}: tune: on a recorded track the run would score the data it was tuned on; "
        "tune with chaostrack tune --split and give the values it finds",
        spec.display_name()));
  if (std::find(request.train_seeds.begin(), request.train_seeds.end(), scored_seed) !=
      request.train_seeds.end())
    throw std::invalid_argument(fmt::format(
        "predictor {}: tune: the training seeds include {}, the seed this run is scored on; "
        "choose seeds disjoint from it",
        spec.display_name(), scored_seed));
  TuneSettings t;
  t.predictor = spec;
  t.predictor.tune.reset();
  t.params = request.params;
  t.objective = request.objective;
  t.train_seeds = request.train_seeds;
  // The run itself is the test: one seed that is not a training seed.
  t.test_seeds = {scored_seed};
  t.algorithm = request.algorithm;
  t.budget = request.budget;
  t.bounds = request.bounds;
  // What defines the result: everything but the predictors, expectations,
  // outputs and the seed scored on (the search never sees it).
  Scenario defining = scenario;
  defining.predictors = {spec};
  defining.expect.clear();
  defining.outputs = {};
  defining.seed = 0;
  const std::string key = "chaostrack.tune/1\n" + save_scenario(defining);
  {
    const std::lock_guard<std::mutex> lock(cache_mutex);
    if (const auto it = memory_cache().find(key); it != memory_cache().end()) {
      record = it->second.second;
      return parse_predictor_spec(it->second.first, "the tune cache");
    }
  }
  const auto dir = tune_cache_directory();
  const auto file =
      dir.empty() ? std::filesystem::path() : dir / fmt::format("{:016x}.json", fnv1a(key));
  if (!file.empty() && std::filesystem::exists(file)) {
    try {
      std::ifstream in(file);
      const auto j = nlohmann::json::parse(in);
      if (j.at("key").get<std::string>() == key) {
        auto tuned = parse_predictor_spec(j.at("predictor").get<std::string>(), file.string());
        record = j.at("record").dump();
        const std::lock_guard<std::mutex> lock(cache_mutex);
        memory_cache()[key] = {j.at("predictor").get<std::string>(), record};
        return tuned;
      }
    } catch (const std::exception &) {
      // an unreadable cache file: tuned again, and written over
    }
  }
  t.validate();
  TuneSettings search = t;
  // The search's own test is skipped: the run scores the tuned setting.
  const TuneReport report = tune(scenario, search);
  nlohmann::json r;
  r["params"] = request.params;
  r["objective"] = request.objective;
  r["train_seeds"] = request.train_seeds;
  r["algorithm"] = request.algorithm;
  r["evaluations"] = report.evaluations.size();
  r["stop"] = report.stop_reason;
  r["train_objective"] = report.evaluations[report.best].objective;
  for (const auto &p : report.parameters)
    r["values"][p.key] = {{"given", p.start}, {"tuned", p.tuned}};
  record = r.dump();
  const std::string yaml = predictor_yaml(report.tuned);
  {
    const std::lock_guard<std::mutex> lock(cache_mutex);
    memory_cache()[key] = {yaml, record};
  }
  if (!file.empty()) { // written whole or not at all
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    const auto partial = file.string() + fmt::format(".partial-{}", fnv1a(record));
    {
      std::ofstream out(partial);
      out << nlohmann::json{{"key", key}, {"predictor", yaml}, {"record", r}}.dump(1) << '\n';
    }
    std::filesystem::rename(partial, file, ec);
    if (ec)
      std::filesystem::remove(partial, ec);
  }
  return report.tuned;
}

} // namespace chaostrack::scenarios
