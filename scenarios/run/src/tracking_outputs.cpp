// What a tracker's run writes, and its table.
#include "chaostrack/scenarios/run/tracking_outputs.hpp"

#include "chaostrack/scenarios/run/run_outputs.hpp"

#include "chaostrack/sim/csv_output.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cmath>
#include <ostream>

namespace chaostrack::scenarios {
namespace {

using json = nlohmann::json;

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json tracker_json(const TrackingResult &r, const TrackerRun &t) {
  json j;
  j["name"] = t.name;
  j["type"] = t.type;
  j["parameters"] = parameters_object(t.parameters);
  j["gospa"] = {{"mean", t.mean_gospa},
                {"localisation", t.mean_localisation},
                {"missed", t.mean_missed},
                {"false", t.mean_false},
                {"missed_targets", t.mean_missed_count},
                {"false_tracks", t.mean_false_count}};
  j["ospa"] = t.mean_ospa;
  j["tracks_started"] = t.tracks_started;
  j["tracks_confirmed"] = t.tracks_confirmed;
  j["false_tracks"] = t.false_tracks;
  j["false_track_life_s"] = t.false_track_life;
  long breaks = 0, switches = 0;
  json targets = json::array();
  for (const auto &m : t.targets) {
    breaks += m.breaks;
    switches += m.id_switches;
    json horizons = json::array();
    for (std::size_t h = 0; h < r.horizons.size(); ++h)
      horizons.push_back({{"horizon", r.horizons[h]},
                          {"seconds", r.horizons[h] * r.interval},
                          {"rmse_3d", finite_or_null(m.rmse[h])},
                          {"scored", m.scored[h]},
                          {"coverage_95", finite_or_null(m.coverage_95[h])},
                          {"with_region", m.with_region[h]},
                          {"nees", finite_or_null(m.nees[h])},
                          {"with_own_covariance", m.with_own[h]}});
    targets.push_back(
        {{"id", m.id},
         {"scans_alive", m.scans_alive},
         {"held_share", m.held_share()},
         {"time_to_confirmed_s", m.time_to_confirmed ? json(*m.time_to_confirmed) : json(nullptr)},
         {"track_breaks", m.breaks},
         {"id_switches", m.id_switches},
         {"horizons", horizons}});
  }
  j["track_breaks"] = breaks;
  j["id_switches"] = switches;
  j["targets"] = targets;
  json horizons = json::array();
  for (std::size_t h = 0; h < r.horizons.size(); ++h)
    horizons.push_back({{"horizon", r.horizons[h]},
                        {"seconds", r.horizons[h] * r.interval},
                        {"rmse_3d", finite_or_null(t.rmse[h])},
                        {"scored", t.scored[h]}});
  j["horizons"] = horizons;
  j["jpda_clusters"] = t.clusters;
  j["jpda_clusters_approximated"] = t.approximated_clusters;
  j["time_per_scan_us"] = t.time_per_scan_us;
  return j;
}

} // namespace

json tracking_json(const TrackingResult &r, const json &expectations) {
  json j;
  j["scenario"] = r.scenario;
  j["seed"] = r.seed;
  const auto &o = r.resolved.tracker->options;
  const auto &g = r.resolved.tracker->gospa;
  j["tracking"] = {
      {"scans", r.scans.size()},
      {"interval_s", r.interval},
      {"targets", r.truths.size()},
      {"detections", r.detections},
      {"false_alarms", r.false_alarms},
      {"association", o.association},
      {"gate_probability", o.gate_probability},
      {"confirm", fmt::format("{} of {}", o.confirm_hits, o.confirm_scans)},
      {"delete_misses", o.delete_misses},
      {"detection_probability", r.detection_probability},
      {"clutter_density", r.clutter_density},
      {"gospa_parameters", {{"c", g.c}, {"p", g.p}, {"alpha", g.alpha}}},
  };
  json trackers = json::array();
  for (const auto &t : r.trackers)
    trackers.push_back(tracker_json(r, t));
  j["tracking"]["trackers"] = trackers;
  j["expectations"] = expectations;
  return j;
}

void write_tracking_outputs(const TrackingResult &r, const std::filesystem::path &dir,
                            const json &expectations) {
  write_run_header(dir, tracking_json(r, expectations), r.scenario, r.resolved);
  write_detections_csv(dir / "detections.csv", r.scans);
  {
    sim::AtomicOutputFile f(dir / "truths.csv");
    auto &out = f.stream();
    out << "t,target,x,y,z\n";
    for (std::size_t k = 0; k < r.scans.size(); ++k)
      for (const auto &t : r.truths)
        if (t.alive[k])
          fmt::print(out, "{},{},{},{},{}\n", r.scans[k].t, csv_field(t.id),
                     t.position(static_cast<Eigen::Index>(k), 0),
                     t.position(static_cast<Eigen::Index>(k), 1),
                     t.position(static_cast<Eigen::Index>(k), 2));
    f.commit();
  }
  {
    sim::AtomicOutputFile f(dir / "tracks.csv");
    auto &out = f.stream();
    out << "t,tracker,track,status,hit,x,y,z,pxx,pxy,pxz,pyy,pyz,pzz,target\n";
    for (const auto &t : r.trackers)
      for (std::size_t k = 0; k < r.scans.size(); ++k)
        for (const auto &s : t.tracks[k]) {
          const auto &P = s.covariance;
          auto cov = [&](int a, int b) {
            return std::isfinite(P(a, b)) ? fmt::format("{}", P(a, b)) : std::string();
          };
          fmt::print(out, "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.scans[k].t,
                     csv_field(t.name), s.id, s.confirmed ? "confirmed" : "tentative",
                     s.hit ? 1 : 0, s.estimate[0], s.estimate[1], s.estimate[2], cov(0, 0),
                     cov(0, 1), cov(0, 2), cov(1, 1), cov(1, 2), cov(2, 2),
                     s.target >= 0 ? csv_field(r.truths[static_cast<std::size_t>(s.target)].id)
                                   : std::string());
        }
    f.commit();
  }
  {
    sim::AtomicOutputFile f(dir / "gospa.csv");
    auto &out = f.stream();
    out << "t,tracker,gospa,localisation,missed,false,missed_targets,false_tracks,ospa\n";
    for (const auto &t : r.trackers)
      for (std::size_t k = 0; k < r.scans.size(); ++k) {
        const auto &g = t.gospa[k];
        fmt::print(out, "{},{},{},{},{},{},{},{},{}\n", r.scans[k].t, csv_field(t.name), g.distance,
                   g.localisation, g.missed, g.false_, g.missed_count, g.false_count, t.ospa[k]);
      }
    f.commit();
  }
  {
    sim::AtomicOutputFile f(dir / "targets.csv");
    auto &out = f.stream();
    out << "tracker,target,scans_alive,held_share,time_to_confirmed_s,track_breaks,id_switches";
    for (int h : r.horizons)
      out << fmt::format(",rmse_3d_h{0},coverage_95_h{0},nees_h{0}", h);
    out << '\n';
    const auto cell = [](double v) { return std::isfinite(v) ? fmt::format("{}", v) : ""; };
    for (const auto &t : r.trackers)
      for (const auto &m : t.targets) {
        fmt::print(out, "{},{},{},{},{},{},{}", csv_field(t.name), csv_field(m.id), m.scans_alive,
                   m.held_share(), m.time_to_confirmed ? cell(*m.time_to_confirmed) : "", m.breaks,
                   m.id_switches);
        for (std::size_t h = 0; h < r.horizons.size(); ++h)
          out << ',' << cell(m.rmse[h]) << ',' << cell(m.coverage_95[h]) << ',' << cell(m.nees[h]);
        out << '\n';
      }
    f.commit();
  }
  {
    sim::AtomicOutputFile f(dir / "metrics.csv");
    auto &out = f.stream();
    out << "scenario,tracker,gospa,gospa_localisation,gospa_missed,gospa_false,ospa,"
           "tracks_confirmed,false_tracks,track_breaks,id_switches";
    for (int h : r.horizons)
      out << fmt::format(",rmse_3d_h{}", h);
    out << ",time_per_scan_us\n";
    for (const auto &t : r.trackers) {
      long breaks = 0, switches = 0;
      for (const auto &m : t.targets) {
        breaks += m.breaks;
        switches += m.id_switches;
      }
      fmt::print(out, "{},{},{},{},{},{},{},{},{},{},{}", csv_field(r.scenario), csv_field(t.name),
                 t.mean_gospa, t.mean_localisation, t.mean_missed, t.mean_false, t.mean_ospa,
                 t.tracks_confirmed, t.false_tracks, breaks, switches);
      for (double e : t.rmse)
        out << ',' << (std::isfinite(e) ? fmt::format("{}", e) : std::string());
      fmt::print(out, ",{}\n", t.time_per_scan_us);
    }
    f.commit();
  }
}

void print_tracking_table(std::ostream &out, const TrackingResult &r) {
  const auto &o = r.resolved.tracker->options;
  fmt::print(out,
             "{}: {} scans of {} s, {} targets, {} detections ({} false alarms); {} association, "
             "gate {}, confirmed at {} of {}\n",
             r.scenario, r.scans.size(), r.interval, r.truths.size(), r.detections, r.false_alarms,
             o.association, o.gate_probability, o.confirm_hits, o.confirm_scans);
  fmt::print(out, "  {:<22} {:>8} {:>7} {:>7} {:>7} {:>6} {:>6} {:>6} {:>6}", "tracker", "GOSPA m",
             "missed", "false", "OSPA", "tracks", "false", "breaks", "swaps");
  for (int h : r.horizons)
    fmt::print(out, " {:>9}", fmt::format("RMSE {:g}s", h * r.interval));
  fmt::print(out, " {:>9}\n", "us/scan");
  for (const auto &t : r.trackers) {
    long breaks = 0, switches = 0;
    for (const auto &m : t.targets) {
      breaks += m.breaks;
      switches += m.id_switches;
    }
    fmt::print(out, "  {:<22} {:>8.2f} {:>7.2f} {:>7.2f} {:>7.2f} {:>6} {:>6} {:>6} {:>6}", t.name,
               t.mean_gospa, t.mean_missed_count, t.mean_false_count, t.mean_ospa,
               t.tracks_confirmed, t.false_tracks, breaks, switches);
    for (double e : t.rmse)
      fmt::print(out, " {:>9.2f}", e);
    fmt::print(out, " {:>9.1f}\n", t.time_per_scan_us);
  }
}

} // namespace chaostrack::scenarios
