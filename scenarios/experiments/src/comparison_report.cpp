// A comparison experiment's report: table.md beside the paper's values, and
// table.csv, summary.csv and horizons.csv with every metric over the runs.
#include "chaostrack/scenarios/experiments/comparison_experiment.hpp"

#include "chaostrack/sim/csv_output.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <fmt/ranges.h>

#include <cmath>

namespace chaostrack::scenarios {
namespace {

std::string cell(double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : "-"; }
std::string cell(const std::optional<double> &v) { return v ? cell(*v) : "-"; }
std::string csv(double v) { return std::isfinite(v) ? fmt::format("{}", v) : ""; }
std::string csv(const std::optional<double> &v) { return v ? csv(*v) : ""; }

// "3-D RMSE" for x, y, z; "RMSE of x" for one axis (a Lorenz coordinate).
std::string rmse_name(const ComparisonReport &r) {
  const auto &axes = r.rows.empty() ? std::vector<std::string>{} : r.rows[0].axes;
  return axes.size() == 1 ? "RMSE of " + axes[0] : fmt::format("{}-D RMSE", axes.size());
}
std::string error_name(const ComparisonReport &r) {
  const auto &axes = r.rows.empty() ? std::vector<std::string>{} : r.rows[0].axes;
  return axes.size() == 1 ? "error of " + axes[0] : fmt::format("{}-D error", axes.size());
}

// "200 (71 %)": its own count, and its share of the samples any scored.
std::string scored_cell(double scored, double any) {
  return any > 0 ? fmt::format("{:.0f} ({:.0f} %)", scored, 100 * scored / any)
                 : fmt::format("{:.0f}", scored);
}

// "worse, x1.8 (Holm p = 0.004; DM p = 0.003)", "best" or "-".
std::string dm_cell(const HorizonSpread &h) {
  if (h.verdict.empty() && !h.vs_best)
    return h.best.empty() ? "-" : "best";
  std::string cell = h.verdict.empty() ? "-" : h.verdict;
  if (h.across_runs && h.across_runs->seeds >= metrics::kMinSeeds && !h.across_runs->identical)
    cell += fmt::format(", x{:.3g} (Holm {})", h.across_runs->rmse_ratio,
                        metrics::p_value_text(h.across_runs->holm_p_value));
  if (h.vs_best)
    cell += h.vs_best->copies > 0
                ? fmt::format("; DM {} ({} copies of a run left out)",
                              metrics::p_value_text(h.vs_best->p_value), h.vs_best->copies)
                : fmt::format("; DM {}", metrics::p_value_text(h.vs_best->p_value));
  return cell;
}

} // namespace

std::string comparison_markdown(const ComparisonReport &r) {
  std::string md = fmt::format("## {}\n\n", r.name);
  if (!r.description.empty())
    md += r.description + "\n\n";
  md += fmt::format("Means over {} seeded runs ({}); the paper's values in the columns marked "
                    "\"paper\" (- where it gives none).\n\n",
                    r.runs, r.varied);
  if (!r.rows.empty() && r.rows.size() > 1)
    md += fmt::format("Every figure is on the common samples, those every predictor scored in a "
                      "run ({:.0f} of the {:.0f} any scored at the next sample); `scored` is each "
                      "predictor's own count and its share of those any scored, so that "
                      "abstaining cannot win the table.\n\n",
                      r.rows[0].common, r.rows[0].any);
  if (!r.tuned.empty()) {
    md += "Baselines declared tuned (`tune:`, on seeds disjoint from the scored ones):\n\n";
    for (const auto &t : r.tuned)
      md += "- " + t + "\n";
    md += "\n";
  }
  md += "| axis | predictor | MSE | paper | RMSE | paper | MAPE | paper | R2 | paper |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t a = 0; a < (r.rows.empty() ? 0 : r.rows[0].axes.size()); ++a)
    for (const auto &row : r.rows) {
      PaperAxisValues pv;
      if (row.paper)
        if (const auto it = row.paper->axes.find(row.axes[a]); it != row.paper->axes.end())
          pv = it->second;
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", row.axes[a],
                        row.name, cell(row.mse[a].mean), cell(pv.mse), cell(row.rmse[a].mean),
                        cell(pv.rmse), cell(row.mape[a].mean), cell(pv.mape), cell(row.r2[a].mean),
                        cell(pv.r2));
    }
  md += fmt::format("\n| predictor | scored | {} (sd over runs) | against the best, over the runs "
                    "| largest {} (worst run) | paper | errors > {} | paper | step time, us | "
                    "paper, us |\n"
                    "|---|---|---|---|---|---|---|---|---|---|\n",
                    rmse_name(r), error_name(r), r.threshold);
  for (const auto &row : r.rows) {
    const auto paper = [&](auto member) -> std::optional<double> {
      return row.paper ? (*row.paper).*member : std::nullopt;
    };
    const auto step_paper = paper(&PaperValues::step_ms);
    md += fmt::format(
        "| {} | {} | {} ({}) | {} | {} ({}) | {} | {:.1f} % | {} | {} | {} |\n", row.name,
        scored_cell(row.scored, row.any), cell(row.rmse_3d.mean), cell(row.rmse_3d.sd),
        row.horizons.empty() ? std::string("-") : dm_cell(row.horizons[0]), cell(row.max_3d.mean),
        cell(row.max_3d.max), cell(paper(&PaperValues::max_3d)), 100 * row.fraction_above.mean,
        paper(&PaperValues::fraction_above)
            ? fmt::format("{:.1f} %", 100 * *paper(&PaperValues::fraction_above))
            : "-",
        cell(row.step_us.mean), step_paper ? cell(1000 * *step_paper) : std::string("-"));
  }
  // Beyond the next sample (the paper has no values here).
  if (r.rows.empty() || r.rows[0].horizons.size() < 2)
    return md;
  md += "\n| predictor |";
  for (const auto &h : r.rows[0].horizons)
    md += fmt::format(" {}, h = {} (sd) | scored | against {} | NEES, coverage |", rmse_name(r),
                      h.horizon, h.best.empty() ? "the best" : h.best);
  md += "\n|---|";
  for (std::size_t i = 0; i < r.rows[0].horizons.size(); ++i)
    md += "---|---|---|---|";
  md += "\n";
  for (const auto &row : r.rows) {
    md += fmt::format("| {} |", row.name);
    for (const auto &h : row.horizons)
      md += fmt::format(
          " {} ({}) | {} | {} | {} |", cell(h.rmse_3d.mean), cell(h.rmse_3d.sd),
          scored_cell(h.scored, h.any), dm_cell(h),
          h.nees ? fmt::format("{}, {:.1f} %{}", cell(h.nees->mean), 100 * h.coverage_95->mean,
                               h.anees && h.anees->steps > 0
                                   ? fmt::format("; ANEES in its band at {:.0f} % of {} samples",
                                                 100 * h.anees->inside, h.anees->steps)
                                   : std::string())
                 : std::string("-"));
    md += "\n";
  }
  return md;
}

namespace {

// seeds,rmse_ratio,ratio_lower,ratio_upper,t_p_value,wilcoxon_p_value,holm_p_value,verdict
std::string seed_columns(const HorizonSpread &h) {
  if (const auto &t = h.across_runs)
    return fmt::format("{},{},{},{},{},{},{},{}", t->seeds, csv(t->rmse_ratio), csv(t->ratio_lower),
                       csv(t->ratio_upper), csv(t->t_p_value), csv(t->wilcoxon_p_value),
                       csv(t->holm_p_value), h.verdict);
  return ",,,,,,," + h.verdict;
}

} // namespace

void write_comparison_report(const ComparisonReport &r, const std::filesystem::path &dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot create output directory '{}': {}", dir.string(), ec.message()));
  sim::AtomicOutputFile table(dir / "table.csv");
  table.stream() << "predictor,type,axis,runs,mse,mse_sd,rmse,rmse_sd,mae,mape,r2,"
                    "paper_mse,paper_rmse,paper_mape,paper_r2\n";
  for (const auto &row : r.rows)
    for (std::size_t a = 0; a < row.axes.size(); ++a) {
      PaperAxisValues pv;
      if (row.paper)
        if (const auto it = row.paper->axes.find(row.axes[a]); it != row.paper->axes.end())
          pv = it->second;
      fmt::print(table.stream(), "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", row.name,
                 row.type, row.axes[a], r.runs, csv(row.mse[a].mean), csv(row.mse[a].sd),
                 csv(row.rmse[a].mean), csv(row.rmse[a].sd), csv(row.mae[a].mean),
                 csv(row.mape[a].mean), csv(row.r2[a].mean), csv(pv.mse), csv(pv.rmse),
                 csv(pv.mape), csv(pv.r2));
    }
  table.commit();
  sim::AtomicOutputFile summary(dir / "summary.csv");
  summary.stream() << "predictor,type,runs,rmse_3d,rmse_3d_sd,max_3d,max_3d_worst,"
                      "fraction_above,step_us,paper_max_3d,paper_fraction_above,paper_step_ms\n";
  for (const auto &row : r.rows) {
    const PaperValues none;
    const PaperValues &p = row.paper ? *row.paper : none;
    fmt::print(summary.stream(), "{},{},{},{},{},{},{},{},{},{},{},{}\n", row.name, row.type,
               r.runs, csv(row.rmse_3d.mean), csv(row.rmse_3d.sd), csv(row.max_3d.mean),
               csv(row.max_3d.max), csv(row.fraction_above.mean), csv(row.step_us.mean),
               csv(p.max_3d), csv(p.fraction_above), csv(p.step_ms));
  }
  summary.commit();
  sim::AtomicOutputFile horizons(dir / "horizons.csv");
  horizons.stream() << "predictor,type,horizon,runs,rmse_3d,rmse_3d_sd,max_3d,max_3d_worst,nees,"
                       "nees_sd,coverage_95,coverage_95_sd,best,seeds,rmse_ratio,ratio_lower,"
                       "ratio_upper,t_p_value,wilcoxon_p_value,holm_p_value,verdict,"
                       "dm_statistic,dm_p_value,dm_samples,dm_lags,nees_inside_runs,"
                       "anees_steps,anees_inside,anees_lower,anees_upper\n";
  for (const auto &row : r.rows)
    for (const auto &h : row.horizons)
      fmt::print(
          horizons.stream(),
          "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", row.name,
          row.type, h.horizon, r.runs, csv(h.rmse_3d.mean), csv(h.rmse_3d.sd), csv(h.max_3d.mean),
          csv(h.max_3d.max), h.nees ? csv(h.nees->mean) : "", h.nees ? csv(h.nees->sd) : "",
          h.coverage_95 ? csv(h.coverage_95->mean) : "",
          h.coverage_95 ? csv(h.coverage_95->sd) : "", h.best, seed_columns(h),
          h.vs_best ? csv(h.vs_best->statistic) : "", h.vs_best ? csv(h.vs_best->p_value) : "",
          h.vs_best ? fmt::format("{}", h.vs_best->samples) : "",
          h.vs_best ? fmt::format("{}", h.vs_best->lags) : "", csv(h.nees_inside_runs),
          h.anees ? fmt::format("{}", h.anees->steps) : "", h.anees ? csv(h.anees->inside) : "",
          h.anees ? csv(h.anees->lower) : "", h.anees ? csv(h.anees->upper) : "");
  horizons.commit();
  // The average NEES over the runs at each sample, where any run scored it.
  sim::AtomicOutputFile anees(dir / "anees.csv");
  anees.stream() << "predictor,horizon,sample,t,runs,anees,lower,upper\n";
  for (const auto &row : r.rows)
    for (const auto &h : row.horizons)
      if (h.anees)
        for (std::size_t k = 0; k < h.anees->anees.size(); ++k)
          if (h.anees->runs[k] > 0)
            fmt::print(anees.stream(), "{},{},{},{},{},{},{},{}\n", row.name, h.horizon, k,
                       k < r.t.size() ? csv(r.t[k]) : "", h.anees->runs[k], csv(h.anees->anees[k]),
                       csv(h.anees->lower), csv(h.anees->upper));
  anees.commit();
  // Each run's figures, enough to recompute every test across the runs.
  sim::AtomicOutputFile runs(dir / "runs.csv");
  runs.stream() << "run,seed,predictor,predictor_seed,horizon,scored,common,any,rmse_3d,max_3d,"
                   "own_rmse_3d,coverage_95\n";
  for (const auto &row : r.per_run)
    fmt::print(runs.stream(), "{},{},{},{},{},{},{},{},{},{},{},{}\n", row.run, row.seed,
               row.predictor, row.predictor_seed ? fmt::format("{:.0f}", *row.predictor_seed) : "",
               row.horizon, row.scored, row.common, row.any, csv(row.rmse_3d), csv(row.max_3d),
               csv(row.own_rmse_3d), csv(row.coverage_95));
  runs.commit();
  sim::AtomicOutputFile md(dir / "table.md");
  md.stream() << comparison_markdown(r);
  md.commit();
}

} // namespace chaostrack::scenarios
