// The sweep's summary: per predictor, error against noise level with the
// spread over seeds, and where each predictor breaks down.
#include "chaostrack/scenarios/run/tuning.hpp"
#include "chaostrack/scenarios/sweeps/sweep.hpp"
#include "chaostrack/sim/csv_output.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

namespace chaostrack::scenarios {
namespace {

// Linear-interpolated percentile (type 7) of sorted values.
double percentile(const std::vector<double> &sorted, double q) {
  if (sorted.empty())
    return std::nan("");
  const double h = (static_cast<double>(sorted.size()) - 1) * q;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

std::string setting_name(const SweepCurve &c) {
  std::string s;
  if (c.outlier_rate)
    s += fmt::format(" outliers {:g}", *c.outlier_rate);
  if (c.dropout)
    s += fmt::format(" dropout {:g}", *c.dropout);
  if (c.detection_probability)
    s += fmt::format(" Pd {:g}", *c.detection_probability);
  if (c.delay)
    s += fmt::format(" delay {:g} s", *c.delay);
  if (c.clutter_rate)
    s += fmt::format(" clutter {:g}", *c.clutter_rate);
  if (!c.association.empty())
    s += " " + c.association;
  return s;
}

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.3g}", v) : "-"; }
std::string csv(double v) { return std::isfinite(v) ? fmt::format("{}", v) : ""; }
std::string csv(const std::optional<double> &v) { return v ? csv(*v) : ""; }

// Median, 10 % and 90 % of the RMSE and of the largest error (a SweepPoint or a HorizonPoint).
template <class Point>
void set_spreads(Point &p, std::vector<double> rmse, std::vector<double> max) {
  std::sort(rmse.begin(), rmse.end());
  std::sort(max.begin(), max.end());
  p.rmse_median = percentile(rmse, 0.5);
  p.rmse_p10 = percentile(rmse, 0.1);
  p.rmse_p90 = percentile(rmse, 0.9);
  p.max_median = percentile(max, 0.5);
  p.max_p10 = percentile(max, 0.1);
  p.max_p90 = percentile(max, 0.9);
}

// Per horizon, the spread over the successful results that scored it.
std::vector<HorizonPoint> horizon_points(const std::vector<const CaseResult *> &rs) {
  std::map<int, std::vector<const HorizonResult *>> by;
  int axes = 3;
  for (const auto *r : rs)
    if (r->ok && (axes = r->axes, true))
      for (const auto &h : r->horizons)
        by[h.horizon].push_back(&h);
  std::vector<HorizonPoint> points;
  for (const auto &[horizon, hs] : by) {
    HorizonPoint p;
    p.horizon = horizon;
    std::vector<double> rmse, max, nees, coverage, sharpness, whole;
    std::vector<std::vector<double>> series; // per seed
    for (const auto *h : hs)
      if (!h->nees_series.empty())
        series.push_back(h->nees_series);
    for (const auto *h : hs) {
      if (h->scored == 0) // a metric of nothing is no value, not a perfect 0
        continue;
      rmse.push_back(h->rmse_3d);
      max.push_back(h->max_3d);
      if (h->nees)
        nees.push_back(*h->nees);
      if (h->coverage_95)
        coverage.push_back(*h->coverage_95);
      if (h->sharpness_95)
        sharpness.push_back(*h->sharpness_95);
      if (h->whole_space_share)
        whole.push_back(*h->whole_space_share);
    }
    for (auto *v : {&sharpness, &whole})
      std::sort(v->begin(), v->end());
    if (!sharpness.empty())
      p.sharpness_median = percentile(sharpness, 0.5);
    if (!whole.empty())
      p.whole_space_median = percentile(whole, 0.5);
    std::sort(nees.begin(), nees.end());
    std::sort(coverage.begin(), coverage.end());
    set_spreads(p, rmse, max);
    if (!nees.empty())
      p.nees_median = percentile(nees, 0.5);
    if (!coverage.empty())
      p.coverage_median = percentile(coverage, 0.5);
    if (!series.empty() && series.size() == hs.size() &&
        std::all_of(series.begin(), series.end(),
                    [&](const auto &v) { return v.size() == series[0].size(); }))
      p.anees = metrics::monte_carlo_nees(series, axes);
    points.push_back(p);
  }
  return points;
}

} // namespace

namespace {

// scenario, outlier, dropout, detection probability, delay, clutter rate,
// association, predictor
using CurveKey = std::tuple<int, double, double, double, double, double, std::string, int>;
CurveKey curve_key(const SweepCase &c) {
  return {c.scenario,
          c.outlier_rate.value_or(-1),
          c.dropout.value_or(-1),
          c.detection_probability.value_or(-1),
          c.delay.value_or(-1),
          c.clutter_rate.value_or(-1),
          c.association,
          c.predictor};
}
// The same setting: every part of the key but the predictor.
bool same_setting(const CurveKey &a, const CurveKey &b) {
  return std::get<0>(a) == std::get<0>(b) && std::get<1>(a) == std::get<1>(b) &&
         std::get<2>(a) == std::get<2>(b) && std::get<3>(a) == std::get<3>(b) &&
         std::get<4>(a) == std::get<4>(b) && std::get<5>(a) == std::get<5>(b) &&
         std::get<6>(a) == std::get<6>(b);
}
using Groups = std::map<CurveKey, std::map<double, std::vector<const CaseResult *>>>;

// Each curve's points against the best predictor of their setting and sigma.
// Holm over each table: its points' t p-values adjusted together, and each
// point's verdict from its own adjusted test (a SweepPoint or a HorizonPoint).
template <class Key, class Point> void holm_verdicts(std::map<Key, std::vector<Point *>> &tables) {
  for (auto &[title, points] : tables) {
    std::vector<double> p;
    for (const auto *q : points)
      p.push_back(q->vs_best->t_p_value);
    const auto adjusted = metrics::holm_adjust(p);
    for (std::size_t k = 0; k < points.size(); ++k) {
      points[k]->vs_best->holm_p_value = adjusted[k];
      points[k]->verdict = metrics::seed_verdict(*points[k]->vs_best);
    }
  }
}

void add_seed_tests(const Sweep &sweep, const Groups &groups, SweepSummary &s) {
  // groups and s.curves are in the same (key) order.
  std::vector<CurveKey> keys;
  for (const auto &[key, by_sigma] : groups)
    keys.push_back(key);
  for (std::size_t i = 0; i < keys.size(); ++i)
    for (std::size_t j = 0; j < s.curves[i].points.size(); ++j) {
      SweepPoint &point = s.curves[i].points[j];
      std::optional<std::size_t> best;
      for (std::size_t o = 0; o < keys.size(); ++o) // the same setting, any predictor
        if (same_setting(keys[o], keys[i]) && j < s.curves[o].points.size() &&
            s.curves[o].points[j].sigma == point.sigma && s.curves[o].points[j].runs > 0 &&
            (!best || s.curves[o].points[j].rmse_median < s.curves[*best].points[j].rmse_median))
          best = o;
      if (!best)
        continue;
      point.best = s.curves[*best].predictor;
      if (*best == i)
        continue;
      std::map<std::uint64_t, double> reference; // seed -> the best's RMSE
      for (const auto *r : groups.at(keys[*best]).at(point.sigma))
        if (r->ok && r->scored > 0)
          reference[sweep.cases.at(r->id).seed] = r->rmse_3d;
      std::vector<double> mine, theirs;
      for (const auto *r : groups.at(keys[i]).at(point.sigma))
        if (const auto it = reference.find(sweep.cases.at(r->id).seed);
            r->ok && r->scored > 0 && it != reference.end() && r->rmse_3d > 0 && it->second > 0) {
          mine.push_back(r->rmse_3d);
          theirs.push_back(it->second);
        }
      point.vs_best = metrics::seed_test(mine, theirs, sweep.cases.at(0).seed);
      if (!point.vs_best)
        point.verdict =
            fmt::format("too few seeds to tell ({} < {})", mine.size(), metrics::kMinSeeds);
    }
  // Holm over each table: the points of one scenario and setting.
  std::map<std::string, std::vector<SweepPoint *>> tables;
  for (auto &c : s.curves)
    for (auto &p : c.points)
      if (p.vs_best)
        tables[c.scenario + setting_name(c)].push_back(&p);
  holm_verdicts(tables);
}

// The same at every horizon: each point's HorizonPoint against the best
// curve's at that horizon, on the cases' RMSE there, Holm over the table's
// points at that horizon.
void add_horizon_seed_tests(const Sweep &sweep, const Groups &groups, SweepSummary &s) {
  std::vector<CurveKey> keys;
  for (const auto &[key, by_sigma] : groups)
    keys.push_back(key);
  const auto same = [&](std::size_t a, std::size_t b) { return same_setting(keys[a], keys[b]); };
  const auto at = [](SweepPoint &p, int horizon) -> HorizonPoint * {
    for (auto &h : p.horizons)
      if (h.horizon == horizon)
        return &h;
    return nullptr;
  };
  // seed -> the case's RMSE at `horizon`, of the cases that scored it.
  const auto by_seed = [&](std::size_t curve, double sigma, int horizon) {
    std::map<std::uint64_t, double> out;
    for (const auto *r : groups.at(keys[curve]).at(sigma))
      if (r->ok)
        for (const auto &h : r->horizons)
          if (h.horizon == horizon && h.scored > 0 && h.rmse_3d > 0)
            out[sweep.cases.at(r->id).seed] = h.rmse_3d;
    return out;
  };
  std::map<std::pair<std::string, int>, std::vector<HorizonPoint *>> tables;
  for (std::size_t i = 0; i < keys.size(); ++i)
    for (std::size_t j = 0; j < s.curves[i].points.size(); ++j) {
      SweepPoint &point = s.curves[i].points[j];
      for (auto &mine : point.horizons) {
        std::optional<std::size_t> best;
        double best_median = 0;
        for (std::size_t o = 0; o < keys.size(); ++o) {
          if (!same(o, i) || j >= s.curves[o].points.size() ||
              s.curves[o].points[j].sigma != point.sigma || s.curves[o].points[j].runs == 0)
            continue;
          const HorizonPoint *theirs = at(s.curves[o].points[j], mine.horizon);
          if (theirs && (!best || theirs->rmse_median < best_median)) {
            best = o;
            best_median = theirs->rmse_median;
          }
        }
        if (!best)
          continue;
        mine.best = s.curves[*best].predictor;
        if (*best == i)
          continue;
        const auto reference = by_seed(*best, point.sigma, mine.horizon);
        std::vector<double> a, b;
        for (const auto &[seed, v] : by_seed(i, point.sigma, mine.horizon))
          if (const auto it = reference.find(seed); it != reference.end()) {
            a.push_back(v);
            b.push_back(it->second);
          }
        mine.vs_best = metrics::seed_test(a, b, sweep.cases.at(0).seed);
        if (mine.vs_best)
          tables[{s.curves[i].scenario + setting_name(s.curves[i]), mine.horizon}].push_back(&mine);
        else
          mine.verdict =
              fmt::format("too few seeds to tell ({} < {})", a.size(), metrics::kMinSeeds);
      }
    }
  holm_verdicts(tables);
}

// A tracker's point: medians over its seeds' cases.
std::optional<TrackingPoint> tracking_point(const std::vector<const CaseResult *> &rs) {
  std::vector<double> gospa, missed, false_, breaks, switches, tracks;
  for (const auto *r : rs)
    if (r->ok && r->tracking) {
      gospa.push_back(r->tracking->gospa);
      missed.push_back(r->tracking->gospa_missed);
      false_.push_back(r->tracking->gospa_false);
      breaks.push_back(r->tracking->track_breaks);
      switches.push_back(r->tracking->id_switches);
      tracks.push_back(r->tracking->false_tracks);
    }
  if (gospa.empty())
    return std::nullopt;
  for (auto *v : {&gospa, &missed, &false_, &breaks, &switches, &tracks})
    std::sort(v->begin(), v->end());
  TrackingPoint p;
  p.gospa_median = percentile(gospa, 0.5);
  p.gospa_p10 = percentile(gospa, 0.1);
  p.gospa_p90 = percentile(gospa, 0.9);
  p.missed_median = percentile(missed, 0.5);
  p.false_median = percentile(false_, 0.5);
  p.breaks_median = percentile(breaks, 0.5);
  p.switches_median = percentile(switches, 0.5);
  p.false_tracks_median = percentile(tracks, 0.5);
  return p;
}

// Each tracker's GOSPA against the tracker of least median GOSPA at its
// setting and sigma: the seed-level tests of the cases' GOSPA, paired by
// seed, Holm over each table (scenario and setting).
void add_gospa_tests(const Sweep &sweep, const Groups &groups, SweepSummary &s) {
  std::vector<CurveKey> keys;
  for (const auto &[key, by_sigma] : groups)
    keys.push_back(key);
  const auto by_seed = [&](std::size_t curve, double sigma) {
    std::map<std::uint64_t, double> out;
    for (const auto *r : groups.at(keys[curve]).at(sigma))
      if (r->ok && r->tracking && r->tracking->gospa > 0)
        out[sweep.cases.at(r->id).seed] = r->tracking->gospa;
    return out;
  };
  std::map<std::string, std::vector<TrackingPoint *>> tables;
  for (std::size_t i = 0; i < keys.size(); ++i)
    for (std::size_t j = 0; j < s.curves[i].points.size(); ++j) {
      SweepPoint &point = s.curves[i].points[j];
      if (!point.tracking)
        continue;
      std::optional<std::size_t> best;
      for (std::size_t o = 0; o < keys.size(); ++o)
        if (same_setting(keys[o], keys[i]) && j < s.curves[o].points.size() &&
            s.curves[o].points[j].sigma == point.sigma && s.curves[o].points[j].tracking &&
            (!best || s.curves[o].points[j].tracking->gospa_median <
                          s.curves[*best].points[j].tracking->gospa_median))
          best = o;
      auto &t = *point.tracking;
      t.best = s.curves[*best].predictor;
      if (*best == i)
        continue;
      const auto reference = by_seed(*best, point.sigma);
      std::vector<double> mine, theirs;
      for (const auto &[seed, v] : by_seed(i, point.sigma))
        if (const auto it = reference.find(seed); it != reference.end()) {
          mine.push_back(v);
          theirs.push_back(it->second);
        }
      t.vs_best = metrics::seed_test(mine, theirs, sweep.cases.at(0).seed);
      if (t.vs_best)
        tables[s.curves[i].scenario + setting_name(s.curves[i])].push_back(&t);
      else
        t.verdict = fmt::format("too few seeds to tell ({} < {})", mine.size(), metrics::kMinSeeds);
    }
  holm_verdicts(tables);
}

} // namespace

SweepSummary summarise_sweep(const Sweep &sweep, const std::vector<CaseResult> &results) {
  SweepSummary s;
  s.name = sweep.name;
  s.cases = static_cast<int>(sweep.cases.size());
  s.breakdown_factor = sweep.breakdown_factor;
  s.varied = sweep.scenarios.empty()
                 ? "over noise on one flight"
                 : varied_in_words(sweep.scenarios.front(), sweep.variation, sweep.vary == "all");
  for (const auto &p : sweep.predictors)
    if (const auto &t = p.spec.tune)
      s.tuned.push_back(fmt::format("{}: {} tuned for {} on seeds {} before each case",
                                    p.spec.display_name(), fmt::join(t->params, ", "), t->objective,
                                    seed_list_text(t->train_seeds)));
  // (scenario, outlier, dropout, predictor) -> sigma -> results: curves of one
  // setting next to each other.
  using Key = CurveKey;
  Groups groups;
  std::map<Key, SweepCurve> curves;
  for (const auto &c : sweep.cases) { // every curve and point, even with no result yet
    const Key key = curve_key(c);
    groups[key][c.sigma];
    auto &curve = curves[key];
    curve.scenario = sweep.scenarios[c.scenario].name;
    curve.predictor = sweep.predictors[c.predictor].spec.display_name();
    curve.outlier_rate = c.outlier_rate;
    curve.dropout = c.dropout;
    curve.detection_probability = c.detection_probability;
    curve.delay = c.delay;
    curve.clutter_rate = c.clutter_rate;
    curve.association = c.association;
  }
  // In case order, not the order threads finished them: sums over seeds (the
  // ANEES) and the seeded bootstrap then give the same bits however the
  // cases ran.
  std::vector<const CaseResult *> in_order;
  for (const auto &r : results)
    in_order.push_back(&r);
  std::stable_sort(in_order.begin(), in_order.end(),
                   [](const CaseResult *a, const CaseResult *b) { return a->id < b->id; });
  for (const CaseResult *r : in_order) {
    const SweepCase &c = sweep.cases.at(r->id);
    groups[curve_key(c)][c.sigma].push_back(r);
    ++s.completed;
    s.failed += r->ok ? 0 : 1;
  }
  for (auto &[key, by_sigma] : groups) {
    SweepCurve curve = curves[key];
    for (const auto &[sigma, rs] : by_sigma) {
      SweepPoint p;
      p.sigma = sigma;
      std::vector<double> rmse, max, noise;
      for (const auto *r : rs) {
        if (!r->ok) {
          ++p.failed;
          continue;
        }
        ++p.runs;
        noise.push_back(r->measurement_error > 0 ? r->measurement_error : sigma);
        if (r->scored == 0)
          continue;
        rmse.push_back(r->rmse_3d);
        max.push_back(r->max_3d);
      }
      set_spreads(p, rmse, max);
      std::sort(noise.begin(), noise.end());
      p.measurement_median = noise.empty() ? sigma : percentile(noise, 0.5);
      p.horizons = horizon_points(rs);
      p.tracking = tracking_point(rs);
      curve.points.push_back(p);
    }
    // Broken down from the smallest sigma > 0 on which the median stays above
    // factor x the measurement's own error at every larger sigma too: the
    // error grows faster than the noise. (A model error that only shows at a
    // small sigma is not it.)
    for (auto p = curve.points.rbegin(); p != curve.points.rend(); ++p) {
      if (p->sigma <= 0 || p->runs == 0)
        continue;
      if (!(p->rmse_median > sweep.breakdown_factor * p->measurement_median))
        break;
      curve.breakdown_sigma = p->sigma;
    }
    s.curves.push_back(std::move(curve));
  }
  add_seed_tests(sweep, groups, s);
  add_horizon_seed_tests(sweep, groups, s);
  add_gospa_tests(sweep, groups, s);
  return s;
}

namespace {

// A markdown table's header: the leading columns, one per sigma of `points`,
// then the trailing ones, and the rule beneath.
std::string sigma_header(const std::vector<std::string> &lead,
                         const std::vector<SweepPoint> &points,
                         const std::vector<std::string> &trail = {}) {
  std::string md = "|", rule = "\n|";
  for (const auto &l : lead)
    md += fmt::format(" {} |", l);
  for (const auto &p : points)
    md += fmt::format(" sigma {:g} |", p.sigma);
  for (const auto &t : trail)
    md += fmt::format(" {} |", t);
  for (std::size_t i = 0; i < lead.size() + points.size() + trail.size(); ++i)
    rule += "---|";
  return md + rule + "\n";
}

// Beyond the next sample: per scenario setting and horizon > 1, the median
// 3-D RMSE; where a covariance exists, the median NEES and 95 % coverage.
std::string horizons_markdown(const SweepSummary &s) {
  std::map<std::string, std::vector<const SweepCurve *>> settings; // in the curves' order
  std::vector<std::string> order;
  for (const auto &c : s.curves) {
    const std::string title = c.scenario + setting_name(c);
    if (!settings.count(title))
      order.push_back(title);
    settings[title].push_back(&c);
  }
  std::string md;
  for (const auto &title : order) {
    const auto &curves = settings[title];
    std::set<int> horizons;
    bool consistency = false;
    for (const auto *c : curves)
      for (const auto &p : c->points)
        for (const auto &h : p.horizons) {
          horizons.insert(h.horizon);
          consistency = consistency || h.nees_median.has_value();
        }
    if (horizons.size() <= 1 && !consistency)
      continue;
    md += fmt::format("\n### {}: by horizon (samples)\n\nMedian 3-D RMSE (m) over the seeds "
                      "[10 %, 90 %]; NEES of a predictor's own covariance and coverage of the 95 % "
                      "region, with the region's mean semi-axis (medians), where there is "
                      "one.\n\n",
                      title);
    md += sigma_header({"predictor", "horizon"}, curves.front()->points);
    for (const auto *c : curves)
      for (int h : horizons) {
        md += fmt::format("| {} | {} |", c->predictor, h);
        for (const auto &p : c->points) {
          const auto it = std::find_if(p.horizons.begin(), p.horizons.end(),
                                       [h](const HorizonPoint &x) { return x.horizon == h; });
          if (it == p.horizons.end()) {
            md += " - |";
            continue;
          }
          md += fmt::format(" {} [{}, {}]", num(it->rmse_median), num(it->rmse_p10),
                            num(it->rmse_p90));
          // The own Gaussian's NEES; every region's coverage, size and
          // whole-space share (a region that is the whole space says little).
          if (it->nees_median)
            md += fmt::format("; NEES {}, {:.0f} %", num(*it->nees_median),
                              100 * it->coverage_median.value_or(NAN));
          else if (it->coverage_median)
            md += fmt::format("; {:.0f} %", 100 * *it->coverage_median);
          if (it->sharpness_median)
            md += fmt::format(", region {} m", num(*it->sharpness_median));
          if (it->whole_space_median && *it->whole_space_median > 0.01)
            md += fmt::format(", whole space {:.0f} %", 100 * *it->whole_space_median);
          if (it->anees && it->anees->steps > 0)
            md += fmt::format("; ANEES in band {:.0f} %", 100 * it->anees->inside);
          if (it->best == c->predictor)
            md += " best";
          else if (!it->verdict.empty())
            md += " " + it->verdict;
          md += " |";
        }
        md += "\n";
      }
  }
  return md;
}

} // namespace

// Where detection probability or delay is swept: per scenario, outlier and
// dropout setting and sigma, each predictor's median RMSE over delay (rows)
// x detection probability (columns), the two axes at a glance.
std::string detection_delay_markdown(const SweepSummary &s) {
  using Table = std::map<std::string, std::map<double, std::map<double, const SweepPoint *>>>;
  std::map<std::tuple<std::string, std::string, double>, Table>
      tables; // (scenario, setting, sigma)
  std::map<std::tuple<std::string, std::string, double>, std::vector<std::string>> order;
  std::set<double> columns;
  for (const auto &c : s.curves) {
    if (!c.detection_probability && !c.delay)
      continue;
    SweepCurve setting = c; // the setting without the two axes
    setting.detection_probability.reset();
    setting.delay.reset();
    for (const auto &p : c.points) {
      const auto key = std::make_tuple(c.scenario, setting_name(setting), p.sigma);
      auto &names = order[key];
      if (std::find(names.begin(), names.end(), c.predictor) == names.end())
        names.push_back(c.predictor);
      const double pd = c.detection_probability.value_or(-1);
      tables[key][c.predictor][c.delay.value_or(-1)][pd] = &p;
      columns.insert(pd);
    }
  }
  std::string md;
  for (const auto &[key, table] : tables) {
    const auto &[scenario, setting, sigma] = key;
    md += fmt::format("\n### {}{}: detection probability x delay, sigma {:g}\n\n"
                      "| predictor | delay (s) |",
                      scenario, setting, sigma);
    for (double pd : columns)
      md += pd < 0 ? std::string(" Pd: the scenario's |") : fmt::format(" Pd {:g} |", pd);
    md += "\n|---|---|";
    for (std::size_t i = 0; i < columns.size(); ++i)
      md += "---|";
    md += "\n";
    for (const auto &name : order.at(key))
      for (const auto &[delay, by_pd] : table.at(name)) {
        md += fmt::format("| {} | {} |", name, delay < 0 ? "-" : fmt::format("{:g}", delay));
        for (double pd : columns) {
          const auto it = by_pd.find(pd);
          md += it == by_pd.end() || it->second->runs == 0
                    ? std::string(" - |")
                    : fmt::format(" {} |", num(it->second->rmse_median));
        }
        md += "\n";
      }
  }
  return md;
}

namespace {

// " worse, x1.8 (Holm p = 0.004)", " best", " too few seeds to tell (3 < 5)".
std::string versus_best(const SweepPoint &p, const std::string &predictor) {
  if (p.best == predictor)
    return " best";
  if (p.vs_best && p.vs_best->seeds >= metrics::kMinSeeds)
    return fmt::format(" {}, x{:.3g} (Holm {})", p.verdict, p.vs_best->rmse_ratio,
                       metrics::p_value_text(p.vs_best->holm_p_value));
  return p.verdict.empty() ? std::string() : " " + p.verdict;
}

} // namespace

namespace {

bool has_tracking(const SweepSummary &s) {
  for (const auto &c : s.curves)
    for (const auto &p : c.points)
      if (p.tracking)
        return true;
  return false;
}

// A tracker's sweep: per setting, each tracker's median GOSPA with its spread
// and its test against the best, then its track counts.
std::string tracking_markdown(const SweepSummary &s) {
  if (!has_tracking(s))
    return "";
  std::string md = "\n### Tracking: GOSPA (m) per scan, median over the seeds [10 %, 90 %]\n\n"
                   "Against the tracker of least median GOSPA at the same setting: the paired "
                   "t test of the per-seed log GOSPA ratios, Holm over the table. Then the "
                   "medians of the missed and false parts of GOSPA^p, of the track breaks, "
                   "identity switches and false tracks per run.\n";
  std::string last;
  for (const auto &c : s.curves) {
    const std::string title = c.scenario + setting_name(c);
    if (title != last) {
      md += "\n" + sigma_header({title}, c.points);
      last = title;
    }
    md += fmt::format("| {} |", c.predictor);
    for (const auto &p : c.points) {
      if (!p.tracking) {
        md += " - |";
        continue;
      }
      const auto &t = *p.tracking;
      md +=
          fmt::format(" {} [{}, {}]{}; missed {}, false {}; breaks {}, switches {}, false "
                      "tracks {} |",
                      num(t.gospa_median), num(t.gospa_p10), num(t.gospa_p90),
                      t.best == c.predictor ? " best" : (t.verdict.empty() ? "" : " " + t.verdict),
                      num(t.missed_median), num(t.false_median), num(t.breaks_median),
                      num(t.switches_median), num(t.false_tracks_median));
    }
    md += "\n";
  }
  return md;
}

// tracking.csv: a row per tracker's point.
void write_tracking_csv(const SweepSummary &s, const std::filesystem::path &path) {
  sim::AtomicOutputFile f(path);
  f.stream() << "scenario,predictor,detection_probability,clutter_rate,association,sigma,runs,"
                "gospa_median,gospa_p10,gospa_p90,missed_median,false_median,breaks_median,"
                "switches_median,false_tracks_median,best,seeds,gospa_ratio,t_p_value,"
                "holm_p_value,verdict\n";
  for (const auto &c : s.curves)
    for (const auto &p : c.points) {
      if (!p.tracking)
        continue;
      const auto &t = *p.tracking;
      const std::string versus =
          t.vs_best ? fmt::format("{},{},{},{}", t.vs_best->seeds, t.vs_best->rmse_ratio,
                                  t.vs_best->t_p_value, t.vs_best->holm_p_value)
                    : std::string(",,,");
      fmt::print(f.stream(), "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", c.scenario,
                 c.predictor, csv(c.detection_probability), csv(c.clutter_rate), c.association,
                 p.sigma, p.runs, csv(t.gospa_median), csv(t.gospa_p10), csv(t.gospa_p90),
                 csv(t.missed_median), csv(t.false_median), csv(t.breaks_median),
                 csv(t.switches_median), csv(t.false_tracks_median), t.best, versus, t.verdict);
    }
  f.commit();
}

} // namespace

std::string sweep_summary_markdown(const SweepSummary &s) {
  std::string md = fmt::format(
      "## Sweep {}\n\n{} of {} cases done, {} failed. Median 3-D RMSE "
      "(m) over the seeds, [10 %, 90 %] in brackets; breaks down at: the "
      "smallest sigma > 0 from which on the median exceeds {:g} x the "
      "measurement's own error (sigma; under a radar its converted noise "
      "per axis) at every larger sigma; against the best at that sigma, in words, "
      "with the pooled RMSE ratio and the paired t test of the per-seed "
      "log RMSE ratios, Holm-adjusted over the table (summary.csv also "
      "has the Wilcoxon signed-rank p and a bootstrap interval of the "
      "ratio); below {} seeds: too few to tell. The seeds vary: {}.\n",
      s.name, s.completed, s.cases, s.failed, s.breakdown_factor, metrics::kMinSeeds, s.varied);
  std::string last;
  for (const auto &c : s.curves) {
    const std::string title = c.scenario + setting_name(c);
    if (title != last) {
      md += fmt::format("\n### {}\n\n", title) +
            sigma_header({"predictor"}, c.points, {"breaks down at"});
      last = title;
    }
    md += fmt::format("| {} |", c.predictor);
    for (const auto &p : c.points)
      md += p.runs == 0 ? (p.failed ? fmt::format(" failed ({}) |", p.failed) : " - |")
                        : fmt::format(" {} [{}, {}]{}{} |", num(p.rmse_median), num(p.rmse_p10),
                                      num(p.rmse_p90), versus_best(p, c.predictor),
                                      p.failed ? fmt::format(" ({} failed)", p.failed) : "");
    md += c.breakdown_sigma ? fmt::format(" {:g} |\n", *c.breakdown_sigma) : " - |\n";
  }
  if (!s.tuned.empty()) {
    md += "\nBaselines declared tuned (`tune:`, on seeds disjoint from the scored ones):\n\n";
    for (const auto &t : s.tuned)
      md += "- " + t + "\n";
  }
  md += horizons_markdown(s);
  md += detection_delay_markdown(s);
  md += tracking_markdown(s);
  return md;
}

void write_sweep_summary(const SweepSummary &s, const std::filesystem::path &dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot create output directory '{}': {}", dir.string(), ec.message()));
  sim::AtomicOutputFile csvf(dir / "summary.csv");
  csvf.stream() << "scenario,predictor,outlier_rate,dropout,detection_probability,delay,sigma,"
                   "runs,failed,rmse_median,"
                   "rmse_p10,rmse_p90,max_median,max_p10,max_p90,breakdown_sigma,horizon,"
                   "nees_median,coverage_median,best,seeds,rmse_ratio,ratio_lower,ratio_upper,"
                   "t_p_value,wilcoxon_p_value,holm_p_value,verdict,anees_steps,anees_inside,"
                   "anees_lower,anees_upper\n";
  // One row per point and horizon (the next sample's first); breakdown_sigma
  // is the next sample's.
  for (const auto &c : s.curves)
    for (const auto &p : c.points) {
      std::vector<HorizonPoint> rows = p.horizons;
      if (rows.empty()) { // no successful run: the point still has its row
        HorizonPoint h;
        h.rmse_median = p.rmse_median, h.rmse_p10 = p.rmse_p10, h.rmse_p90 = p.rmse_p90;
        h.max_median = p.max_median, h.max_p10 = p.max_p10, h.max_p90 = p.max_p90;
        rows.push_back(h);
      }
      // The next sample's test against the best: the point's.
      std::string versus = ",,,,,,,";
      if (const auto &t = p.vs_best)
        versus = fmt::format("{},{},{},{},{},{},{},{}", t->seeds, t->rmse_ratio, t->ratio_lower,
                             t->ratio_upper, t->t_p_value, t->wilcoxon_p_value, t->holm_p_value,
                             p.verdict);
      else if (!p.verdict.empty())
        versus = ",,,,,,," + p.verdict;
      // Each horizon's test against the best at that horizon (the next
      // sample's: the point's own, the same test).
      const auto versus_of = [&](const HorizonPoint &h) {
        if (h.horizon == 1 || (!h.vs_best && h.verdict.empty()))
          return h.horizon == 1 ? versus : std::string(",,,,,,,");
        if (const auto &t = h.vs_best)
          return fmt::format("{},{},{},{},{},{},{},{}", t->seeds, t->rmse_ratio, t->ratio_lower,
                             t->ratio_upper, t->t_p_value, t->wilcoxon_p_value, t->holm_p_value,
                             h.verdict);
        return ",,,,,,," + h.verdict;
      };
      for (const auto &h : rows)
        fmt::print(csvf.stream(),
                   "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                   c.scenario, c.predictor, csv(c.outlier_rate), csv(c.dropout),
                   csv(c.detection_probability), csv(c.delay), p.sigma, p.runs, p.failed,
                   csv(h.rmse_median), csv(h.rmse_p10), csv(h.rmse_p90), csv(h.max_median),
                   csv(h.max_p10), csv(h.max_p90), csv(c.breakdown_sigma), h.horizon,
                   csv(h.nees_median), csv(h.coverage_median),
                   h.horizon == 1 || h.best.empty() ? p.best : h.best, versus_of(h),
                   h.anees ? fmt::format("{},{},{},{}", h.anees->steps, csv(h.anees->inside),
                                         csv(h.anees->lower), csv(h.anees->upper))
                           : std::string(",,,"));
    }
  csvf.commit();
  if (has_tracking(s))
    write_tracking_csv(s, dir / "tracking.csv");
  sim::AtomicOutputFile md(dir / "summary.md");
  md.stream() << sweep_summary_markdown(s);
  md.commit();
}

} // namespace chaostrack::scenarios
