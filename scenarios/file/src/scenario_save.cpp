#include "chaostrack/scenarios/file/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <fmt/format.h>

#include <cmath>

namespace chaostrack::scenarios {
namespace {

// Numbers in their shortest round-trip form, so save -> load is exact.
std::string num(double v) { return fmt::format("{}", v); }

void emit_triple(YAML::Emitter &out, const std::array<double, 3> &v) {
  out << YAML::Flow << YAML::BeginSeq << num(v[0]) << num(v[1]) << num(v[2]) << YAML::EndSeq;
}

void emit_expectations(YAML::Emitter &out, const std::vector<Expectation> &list) {
  if (list.empty())
    return;
  out << YAML::Key << "expect" << YAML::Value << YAML::BeginSeq;
  for (const auto &e : list) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "predictor" << YAML::Value
        << YAML::DoubleQuoted << e.predictor << YAML::Key << "metric" << YAML::Value << e.metric;
    if (!e.axis.empty())
      out << YAML::Key << "axis" << YAML::Value << e.axis;
    if (e.horizon != 1)
      out << YAML::Key << "horizon" << YAML::Value << e.horizon;
    if (e.min)
      out << YAML::Key << "min" << YAML::Value << num(*e.min);
    if (e.max)
      out << YAML::Key << "max" << YAML::Value << num(*e.max);
    if (e.min_ratio)
      out << YAML::Key << "min_ratio" << YAML::Value << num(*e.min_ratio);
    if (e.max_ratio)
      out << YAML::Key << "max_ratio" << YAML::Value << num(*e.max_ratio);
    if (!e.of.empty())
      out << YAML::Key << "of" << YAML::Value << YAML::DoubleQuoted << e.of;
    if (e.rank)
      out << YAML::Key << "rank" << YAML::Value << *e.rank;
    if (!e.not_worse_than.empty())
      out << YAML::Key << "not_worse_than" << YAML::Value << YAML::DoubleQuoted << e.not_worse_than
          << YAML::Key << "p" << YAML::Value << num(e.p);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

void emit_integrator(YAML::Emitter &out, const IntegratorSpec &i) {
  out << YAML::Key << "integrator" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "method" << YAML::Value << i.method;
  out << YAML::Key << "rtol" << YAML::Value << num(i.rtol);
  out << YAML::Key << "atol" << YAML::Value << num(i.atol);
  if (i.step > 0)
    out << YAML::Key << "step" << YAML::Value << num(i.step);
  out << YAML::EndMap;
}

void emit_source(YAML::Emitter &out, const Source &source) {
  out << YAML::Key << "source" << YAML::Value << YAML::BeginMap;
  if (const auto *u = std::get_if<UavSource>(&source)) {
    out << YAML::Key << "type" << YAML::Value << "uav3dof";
    out << YAML::Key << "initial" << YAML::Value << YAML::Flow << YAML::BeginMap;
    const char *names[] = {"x", "y", "z", "v", "theta", "psi"};
    for (int i = 0; i < 6; ++i)
      out << YAML::Key << names[i] << YAML::Value << num(u->initial[i]);
    out << YAML::EndMap;
    out << YAML::Key << "gravity" << YAML::Value << num(u->gravity);
    const auto &g = u->guidance;
    out << YAML::Key << "guidance" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "k_theta" << YAML::Value << num(g.k_theta) << YAML::Key << "k_speed"
        << YAML::Value << num(g.k_speed) << YAML::Key << "max_climb_rate" << YAML::Value
        << num(g.max_climb_rate) << YAML::Key << "F_min" << YAML::Value << num(g.F_min) << YAML::Key
        << "F_max" << YAML::Value << num(g.F_max) << YAML::Key << "T_min" << YAML::Value
        << num(g.T_min) << YAML::Key << "T_max" << YAML::Value << num(g.T_max);
    out << YAML::EndMap;
    emit_integrator(out, u->integrator);
    out << YAML::Key << "maneuvers" << YAML::Value << YAML::BeginSeq;
    for (const auto &m : u->maneuvers) {
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "maneuver" << YAML::Value << m.kind;
      if (m.duration > 0) // none: a goal ends it
        out << YAML::Key << "duration" << YAML::Value << num(m.duration);
      for (const auto &[k, v] : m.values)
        out << YAML::Key << k << YAML::Value << num(v);
      if (!m.points.empty()) {
        out << YAML::Key << "points" << YAML::Value << YAML::BeginSeq;
        for (const auto &point : m.points) {
          out << YAML::BeginMap;
          for (const auto &[k, v] : point)
            out << YAML::Key << k << YAML::Value << num(v);
          out << YAML::EndMap;
        }
        out << YAML::EndSeq;
      }
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  } else if (const auto *l = std::get_if<LorenzSource>(&source)) {
    out << YAML::Key << "type" << YAML::Value << "lorenz";
    out << YAML::Key << "sigma" << YAML::Value << num(l->sigma);
    out << YAML::Key << "r" << YAML::Value << num(l->r);
    out << YAML::Key << "b" << YAML::Value << num(l->b);
    out << YAML::Key << "initial" << YAML::Value;
    emit_triple(out, l->initial);
    out << YAML::Key << "observe" << YAML::Value << l->observe;
    emit_integrator(out, l->integrator);
  } else if (const auto *k = std::get_if<KinematicSource>(&source)) {
    out << YAML::Key << "type" << YAML::Value << "kinematic";
    out << YAML::Key << "model" << YAML::Value << k->model;
    out << YAML::Key << "process_noise" << YAML::Value << num(k->process_noise);
    out << YAML::Key << "position" << YAML::Value;
    emit_triple(out, k->position);
    out << YAML::Key << "velocity" << YAML::Value;
    emit_triple(out, k->velocity);
    if (k->model == "ca") {
      out << YAML::Key << "acceleration" << YAML::Value;
      emit_triple(out, k->acceleration);
    }
    if (k->seed)
      out << YAML::Key << "seed" << YAML::Value << *k->seed;
  } else {
    const auto &c = std::get<CsvSource>(source);
    out << YAML::Key << "type" << YAML::Value << c.format;
    out << YAML::Key << "file" << YAML::Value << c.file;
    if (c.format == "igc")
      out << YAML::Key << "altitude" << YAML::Value << c.altitude;
    if (c.format != "csv") {
      // geodetic by definition: no columns or time unit
    } else if (c.columns == "map") {
      out << YAML::Key << "columns" << YAML::Value << YAML::Flow << YAML::BeginMap;
      for (const auto &[role, column] : c.column_map) {
        out << YAML::Key << role << YAML::Value;
        if (column[0] == '#')
          out << std::stoi(column.substr(1));
        else
          out << YAML::DoubleQuoted << column;
      }
      out << YAML::EndMap;
    } else {
      out << YAML::Key << "columns" << YAML::Value << c.columns;
    }
    if (c.format == "csv")
      out << YAML::Key << "time_unit" << YAML::Value << c.time_unit;
    if (c.observe != "xyz")
      out << YAML::Key << "observe" << YAML::Value << c.observe;
    out << YAML::Key << "resample" << YAML::Value << c.resample;
    if (c.origin)
      out << YAML::Key << "origin" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
          << "lat" << YAML::Value << num((*c.origin)[0]) << YAML::Key << "lon" << YAML::Value
          << num((*c.origin)[1]) << YAML::Key << "alt" << YAML::Value << num((*c.origin)[2])
          << YAML::EndMap;
    if (c.max_gap)
      out << YAML::Key << "max_gap" << YAML::Value << num(*c.max_gap);
    if (c.start_share)
      out << YAML::Key << "start_share" << YAML::Value << num(*c.start_share);
  }
  out << YAML::EndMap;
}

void emit_sensor(YAML::Emitter &out, const SensorSpec &s) {
  out << YAML::Key << "sensor" << YAML::Value << YAML::BeginMap;
  if (s.interval)
    out << YAML::Key << "interval" << YAML::Value << num(*s.interval);
  out << YAML::Key << "gaussian" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
      << "sigma" << YAML::Value;
  emit_triple(out, s.sigma);
  if (s.gaussian_seed)
    out << YAML::Key << "seed" << YAML::Value << *s.gaussian_seed;
  out << YAML::EndMap;
  out << YAML::Key << "outliers" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
      << "model" << YAML::Value << s.outlier_model << YAML::Key << "rate" << YAML::Value
      << num(s.outlier_rate) << YAML::Key << "scale" << YAML::Value << num(s.outlier_scale)
      << YAML::Key << "dof" << YAML::Value << num(s.outlier_dof);
  if (s.outlier_seed)
    out << YAML::Key << "seed" << YAML::Value << *s.outlier_seed;
  out << YAML::EndMap;
  out << YAML::Key << "dropout" << YAML::Value << YAML::Flow << YAML::BeginMap;
  if (s.dropout_missing_fraction)
    out << YAML::Key << "missing_fraction" << YAML::Value << num(*s.dropout_missing_fraction);
  else
    out << YAML::Key << "probability" << YAML::Value << num(s.dropout_probability);
  out << YAML::Key << "burst" << YAML::Value << s.dropout_burst;
  if (s.dropout_seed)
    out << YAML::Key << "seed" << YAML::Value << *s.dropout_seed;
  out << YAML::EndMap;
  out << YAML::Key << "bias" << YAML::Value;
  emit_triple(out, s.bias);
  out << YAML::Key << "quantization" << YAML::Value << num(s.quantization);
  if (const auto &r = s.radar) { // only where given: older scenarios save as they did
    out << YAML::Key << "radar" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "site" << YAML::Value;
    emit_triple(out, r->site);
    out << YAML::Key << "range_sigma" << YAML::Value << num(r->range_sigma);
    out << YAML::Key << "azimuth_sigma" << YAML::Value << num(r->azimuth_sigma);
    out << YAML::Key << "elevation_sigma" << YAML::Value << num(r->elevation_sigma);
    if (r->range_rate_sigma)
      out << YAML::Key << "range_rate_sigma" << YAML::Value << num(*r->range_rate_sigma);
    out << YAML::Key << "detection_probability" << YAML::Value << num(r->detection_probability);
    if (r->max_range)
      out << YAML::Key << "max_range" << YAML::Value << num(*r->max_range);
    out << YAML::Key << "boresight" << YAML::Value << num(r->boresight);
    out << YAML::Key << "half_width" << YAML::Value << num(r->half_width);
    out << YAML::Key << "min_elevation" << YAML::Value << num(r->min_elevation);
    out << YAML::Key << "max_elevation" << YAML::Value << num(r->max_elevation);
    out << YAML::Key << "covariance" << YAML::Value << (r->covariance ? "true" : "false");
    if (r->seed)
      out << YAML::Key << "seed" << YAML::Value << *r->seed;
    if (r->detection_seed)
      out << YAML::Key << "detection_seed" << YAML::Value << *r->detection_seed;
    out << YAML::EndMap;
  }
  if (const auto &c = s.clutter) {
    out << YAML::Key << "clutter" << YAML::Value << YAML::Flow << YAML::BeginMap;
    if (c->rate)
      out << YAML::Key << "rate" << YAML::Value << num(*c->rate);
    if (c->density)
      out << YAML::Key << "density" << YAML::Value << num(*c->density);
    if (c->box) {
      out << YAML::Key << "box" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (double v : *c->box)
        out << num(v);
      out << YAML::EndSeq;
    }
    out << YAML::Key << "margin" << YAML::Value << num(c->margin);
    if (c->seed)
      out << YAML::Key << "seed" << YAML::Value << *c->seed;
    out << YAML::EndMap;
  }
  if (const auto &l = s.latency) {
    out << YAML::Key << "latency" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "delay" << YAML::Value << num(l->delay);
    out << YAML::Key << "jitter" << YAML::Value << num(l->jitter);
    out << YAML::Key << "distribution" << YAML::Value << l->distribution;
    if (l->seed)
      out << YAML::Key << "seed" << YAML::Value << *l->seed;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
}

// What flies (one source, several targets or recorded detections) and the tracker.
void emit_what_flies(YAML::Emitter &out, const Scenario &s) {
  if (s.detections) {
    out << YAML::Key << "detections" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
        << "file" << YAML::Value << YAML::DoubleQuoted << s.detections->file;
    if (!s.detections->truths.empty())
      out << YAML::Key << "truths" << YAML::Value << YAML::DoubleQuoted << s.detections->truths;
    if (const auto &site = s.detections->site) {
      out << YAML::Key << "site" << YAML::Value;
      emit_triple(out, *site);
      out << YAML::Key << "range_sigma" << YAML::Value << num(s.detections->range_sigma)
          << YAML::Key << "azimuth_sigma" << YAML::Value << num(s.detections->azimuth_sigma)
          << YAML::Key << "elevation_sigma" << YAML::Value << num(s.detections->elevation_sigma);
    }
    out << YAML::EndMap;
  } else if (!s.targets.empty()) {
    out << YAML::Key << "targets" << YAML::Value << YAML::BeginSeq;
    for (const auto &t : s.targets) {
      out << YAML::BeginMap << YAML::Key << "id" << YAML::Value << YAML::DoubleQuoted << t.id;
      if (t.start)
        out << YAML::Key << "start" << YAML::Value << num(*t.start);
      if (t.end)
        out << YAML::Key << "end" << YAML::Value << num(*t.end);
      emit_source(out, t.source);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  } else {
    emit_source(out, s.source);
  }
  if (const auto &k = s.tracker) {
    const auto &o = k->options;
    out << YAML::Key << "tracker" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "association" << YAML::Value << o.association;
    out << YAML::Key << "gate_probability" << YAML::Value << num(o.gate_probability);
    out << YAML::Key << "max_speed" << YAML::Value << num(o.max_speed);
    out << YAML::Key << "confirm_hits" << YAML::Value << o.confirm_hits;
    out << YAML::Key << "confirm_scans" << YAML::Value << o.confirm_scans;
    out << YAML::Key << "delete_misses" << YAML::Value << o.delete_misses;
    if (std::isfinite(o.max_position_std))
      out << YAML::Key << "max_position_std" << YAML::Value << num(o.max_position_std);
    if (k->detection_probability_given)
      out << YAML::Key << "detection_probability" << YAML::Value << num(o.detection_probability);
    if (k->clutter_density_given)
      out << YAML::Key << "clutter_density" << YAML::Value << num(o.clutter_density);
    out << YAML::Key << "max_events" << YAML::Value << o.max_events;
    out << YAML::Key << "gospa" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "c"
        << YAML::Value << num(k->gospa.c) << YAML::Key << "p" << YAML::Value << num(k->gospa.p)
        << YAML::Key << "alpha" << YAML::Value << num(k->gospa.alpha) << YAML::EndMap;
    out << YAML::EndMap;
  }
}

void emit_predictor(YAML::Emitter &out, const predictor::PredictorSpec &p) {
  out << YAML::Flow << YAML::BeginMap << YAML::Key << "type" << YAML::Value << p.type;
  if (!p.label.empty())
    out << YAML::Key << "label" << YAML::Value << YAML::DoubleQuoted << p.label;
  if (p.calibrate.mode == predictor::CalibrationSpec::Mode::never) {
    out << YAML::Key << "calibrate" << YAML::Value << false;
  } else if (p.calibrate.mode == predictor::CalibrationSpec::Mode::always) {
    const auto &c = p.calibrate;
    out << YAML::Key << "calibrate" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
        << "coverage" << YAML::Value << num(c.coverage) << YAML::Key << "window" << YAML::Value
        << c.window << YAML::Key << "method" << YAML::Value << c.method << YAML::Key << "gamma"
        << YAML::Value << num(c.gamma) << YAML::EndMap;
  }
  if (p.tune) {
    const auto &t = *p.tune;
    out << YAML::Key << "tune" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "params" << YAML::Value << YAML::Flow << t.params;
    out << YAML::Key << "objective" << YAML::Value << t.objective;
    out << YAML::Key << "train_seeds" << YAML::Value << YAML::Flow << t.train_seeds;
    out << YAML::Key << "algorithm" << YAML::Value << t.algorithm;
    out << YAML::Key << "budget" << YAML::Value << t.budget;
    if (!t.bounds.empty()) {
      out << YAML::Key << "bounds" << YAML::Value << YAML::Flow << YAML::BeginMap;
      for (const auto &[key, b] : t.bounds)
        out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << num(b.first)
            << num(b.second) << YAML::EndSeq;
      out << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  for (const auto &[key, value] : p.parameters.values()) {
    out << YAML::Key << key << YAML::Value;
    if (const auto *d = std::get_if<double>(&value))
      out << num(*d);
    else if (const auto *b = std::get_if<bool>(&value))
      out << (*b ? "true" : "false");
    else if (const auto *t = std::get_if<std::string>(&value))
      out << YAML::DoubleQuoted << *t;
    else if (const auto *members = std::get_if<predictor::ParameterList>(&value)) {
      out << YAML::Flow << YAML::BeginSeq;
      for (const auto &member : *members)
        emit_predictor(out, predictor::member_spec(member));
      out << YAML::EndSeq;
    } else if (const auto *w = std::get_if<std::vector<std::string>>(&value)) {
      out << YAML::Flow << YAML::BeginSeq;
      for (const auto &x : *w)
        out << YAML::DoubleQuoted << x;
      out << YAML::EndSeq;
    } else {
      out << YAML::Flow << YAML::BeginSeq;
      for (double x : std::get<std::vector<double>>(value))
        out << num(x);
      out << YAML::EndSeq;
    }
  }
  out << YAML::EndMap;
}

} // namespace

std::string predictor_yaml(const predictor::PredictorSpec &spec) {
  YAML::Emitter out;
  emit_predictor(out, spec);
  return out.c_str();
}

std::string save_scenario(const Scenario &s) {
  YAML::Emitter out;
  if (!s.python_files.empty()) { // types a Python file registers: it must be given again
    std::string how = "its predictor types come from Python files: run it with";
    for (const auto &f : s.python_files)
      how += " --python " + f;
    out << YAML::Comment(how) << YAML::Newline;
  }
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << s.name;
  out << YAML::Key << "description" << YAML::Value << YAML::DoubleQuoted << s.description;
  out << YAML::Key << "seed" << YAML::Value << s.seed;
  if (s.allow_unscored)
    out << YAML::Key << "allow_unscored" << YAML::Value << true;
  if (!s.plugins.empty()) { // absolute: the saved file may live elsewhere
    out << YAML::Key << "plugins" << YAML::Value << YAML::BeginSeq;
    for (const auto &p : s.plugins)
      out << YAML::DoubleQuoted << p;
    out << YAML::EndSeq;
  }
  emit_what_flies(out, s);
  out << YAML::Key << "sampling" << YAML::Value << YAML::BeginMap;
  if (s.sampling.interval)
    out << YAML::Key << "interval" << YAML::Value << num(*s.sampling.interval);
  if (s.sampling.duration)
    out << YAML::Key << "duration" << YAML::Value << num(*s.sampling.duration);
  if (s.sampling.samples)
    out << YAML::Key << "samples" << YAML::Value << *s.sampling.samples;
  out << YAML::EndMap;
  if (!s.detections) // recorded detections were sensed already
    emit_sensor(out, s.sensor);
  out << YAML::Key << "predictors" << YAML::Value << YAML::BeginSeq;
  for (const auto &p : s.predictors)
    emit_predictor(out, p);
  out << YAML::EndSeq;
  const auto &m = s.metrics.options;
  out << YAML::Key << "metrics" << YAML::Value << YAML::BeginMap << YAML::Key << "warmup"
      << YAML::Value << m.warmup << YAML::Key << "threshold" << YAML::Value << num(m.threshold)
      << YAML::Key << "block" << YAML::Value << m.block << YAML::Key << "mape_floor" << YAML::Value
      << num(m.mape_floor) << YAML::Key << "against_measurements" << YAML::Value
      << s.metrics.against_measurements;
  if (s.metrics.horizons_s.empty()) {
    out << YAML::Key << "horizons" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int h : s.metrics.horizons)
      out << h;
  } else {
    out << YAML::Key << "horizons_s" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (double h : s.metrics.horizons_s)
      out << num(h);
  }
  out << YAML::EndSeq << YAML::EndMap;
  out << YAML::Key << "outputs" << YAML::Value << YAML::BeginMap << YAML::Key << "trajectory_csv"
      << YAML::Value << s.outputs.trajectory_csv << YAML::Key << "metrics_csv" << YAML::Value
      << s.outputs.metrics_csv << YAML::Key << "plots" << YAML::Value << s.outputs.plots
      << YAML::Key << "video" << YAML::Value << s.outputs.video << YAML::EndMap;
  emit_expectations(out, s.expect);
  out << YAML::EndMap;
  if (!out.good())
    throw std::logic_error("YAML emitter: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

} // namespace chaostrack::scenarios
