// The chaostrack Python module's contents (_chaostrack; the package
// chaostrack wraps it): scenarios as dicts and YAML, simulation and runs with
// numpy arrays, predictors written in Python. The GIL is released while C++
// runs. Defined once, for the extension module and for the interpreter the
// chaostrack command embeds.
#include "define_module.hpp"

#include "chaostrack/predictor/factory.hpp"
#include "chaostrack/predictor/plugin.hpp"
#include "chaostrack/render/run_render.hpp"
#include "chaostrack/render/sweep_plots.hpp"
#include "chaostrack/report/html_report.hpp"
#include "chaostrack/scenarios/expectations/expectations.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/run_outputs.hpp"
#include "chaostrack/scenarios/run/runner.hpp"
#include "chaostrack/scenarios/run/tracking_run.hpp"
#include "chaostrack/scenarios/run/tuning.hpp"
#include "chaostrack/scenarios/sweeps/sweep.hpp"
#include "chaostrack/sim/sensor.hpp"

#include "python_predictor.hpp"
#include "yaml_objects.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <map>
#include <type_traits>

namespace py = pybind11;
using namespace chaostrack;
using scenarios::Scenario;

namespace {

py::array_t<bool> mask(const std::vector<bool> &v) {
  py::array_t<bool> a(static_cast<py::ssize_t>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i)
    a.mutable_at(i) = v[i];
  return a;
}

scenarios::RunOptions options(std::optional<std::uint64_t> seed, std::optional<int> samples) {
  scenarios::RunOptions o;
  o.seed = seed;
  o.max_samples = samples;
  return o;
}

// predictors=: dicts as in a file's list, or chaostrack.Predictor objects.
// The scenario's expectations on a predictor none of its predictors is (by
// name, label or type; "*" is each): not checked, and said so.
std::vector<std::string> keep_applicable_expectations(Scenario &s) {
  std::vector<std::string> dropped;
  std::vector<scenarios::Expectation> kept;
  for (const auto &e : s.expect) {
    bool applies = e.predictor == "*";
    for (const auto &p : s.predictors)
      applies = applies || e.predictor == p.display_name() || e.predictor == p.label ||
                e.predictor == p.type;
    if (applies)
      kept.push_back(e);
    else
      dropped.push_back(fmt::format("expect: {} of '{}' (line {}) is not checked: predictors= "
                                    "does not run it",
                                    scenarios::expectation_subject(e), e.predictor, e.line));
  }
  s.expect = std::move(kept);
  return dropped;
}

void replace_predictors(Scenario &s, const py::list &predictors, python::HeldObjects &held) {
  s.predictors.clear();
  std::map<std::string, int> defaults; // instances of one class without a name: -2, -3, ...
  for (const auto &item : predictors) {
    if (py::isinstance<py::dict>(item)) {
      // Read as a file's list entry, checked for this scenario's axes.
      py::dict file;
      file["name"] = "predictors";
      file["source"] =
          py::dict(py::arg("type") = scenarios::scenario_axes(s) == 3 ? "kinematic" : "lorenz");
      file["predictors"] = py::make_tuple(item);
      s.predictors.push_back(
          scenarios::parse_scenario(python::python_to_yaml(file), "predictors=", s.base_directory)
              .predictors.at(0));
    } else if (py::hasattr(item, "step")) {
      predictor::PredictorSpec spec{"python", "", {}};
      if (py::hasattr(item, "name")) {
        spec.label = py::str(item.attr("name"));
      } else {
        spec.label = py::str(item.get_type().attr("__name__"));
        if (const int n = ++defaults[spec.label]; n > 1)
          spec.label += fmt::format("-{}", n);
      }
      spec.parameters.set("handle",
                          static_cast<double>(held.hold(py::reinterpret_borrow<py::object>(item))));
      s.predictors.push_back(spec);
    } else {
      throw py::type_error("predictors= holds dicts ({'type': ...}) or chaostrack.Predictor "
                           "objects, not " +
                           py::repr(item).cast<std::string>());
    }
  }
}

py::object value(const predictor::ParameterValue &v) {
  return std::visit(
      [](const auto &x) -> py::object {
        if constexpr (std::is_same_v<std::decay_t<decltype(x)>, predictor::ParameterList>) {
          py::list members; // a mixture's: one dict each
          for (const auto &member : x) {
            py::dict d;
            for (const auto &[key, inner] : member.values())
              d[py::str(key)] = value(inner);
            members.append(d);
          }
          return std::move(members);
        } else {
          return py::cast(x);
        }
      },
      v);
}

py::dict summary_dict(const scenarios::SweepSummary &s) {
  py::list curves;
  for (const auto &c : s.curves) {
    py::list points;
    for (const auto &p : c.points) {
      py::list horizons;
      for (const auto &h : p.horizons)
        horizons.append(
            py::dict(py::arg("horizon") = h.horizon, py::arg("rmse_median") = h.rmse_median,
                     py::arg("rmse_p10") = h.rmse_p10, py::arg("rmse_p90") = h.rmse_p90,
                     py::arg("max_median") = h.max_median, py::arg("nees_median") = h.nees_median,
                     py::arg("coverage_median") = h.coverage_median));
      points.append(py::dict(py::arg("sigma") = p.sigma, py::arg("runs") = p.runs,
                             py::arg("failed") = p.failed, py::arg("rmse_median") = p.rmse_median,
                             py::arg("rmse_p10") = p.rmse_p10, py::arg("rmse_p90") = p.rmse_p90,
                             py::arg("max_median") = p.max_median, py::arg("horizons") = horizons));
    }
    curves.append(py::dict(
        py::arg("scenario") = c.scenario, py::arg("predictor") = c.predictor,
        py::arg("outlier_rate") = c.outlier_rate, py::arg("dropout") = c.dropout,
        py::arg("detection_probability") = c.detection_probability, py::arg("delay") = c.delay,
        py::arg("breakdown_sigma") = c.breakdown_sigma, py::arg("points") = points));
  }
  return py::dict(py::arg("name") = s.name, py::arg("cases") = s.cases,
                  py::arg("completed") = s.completed, py::arg("failed") = s.failed,
                  py::arg("curves") = curves);
}

} // namespace

void chaostrack::python::define_module(py::module_ &m) {
  define_tracking(m);
  m.doc() = "chaostrack: online trajectory prediction of maneuvering targets (C++ underneath)";
  py::register_exception<scenarios::ScenarioError>(m, "ScenarioError", PyExc_ValueError);
  python::register_python_types();

  py::class_<Scenario>(m, "Scenario", "A scenario: what flies, how it is sensed, what predicts")
      .def_static(
          "from_yaml",
          [](const std::string &text, const std::filesystem::path &base) {
            return scenarios::parse_scenario(text, "<yaml>", base);
          },
          py::arg("text"), py::arg("base_directory") = ".")
      .def_static(
          "from_dict",
          [](const py::dict &d, const std::filesystem::path &base) {
            return scenarios::parse_scenario(python::python_to_yaml(d), "dict", base);
          },
          py::arg("d"), py::arg("base_directory") = ".",
          "The YAML format as a dict: same keys, defaults and checks (ScenarioError)")
      .def("to_yaml", &scenarios::save_scenario, "Every default written out")
      .def("to_dict",
           [](const Scenario &s) { return python::yaml_to_python(scenarios::save_scenario(s)); })
      .def_property_readonly("name", [](const Scenario &s) { return s.name; })
      .def_property_readonly("seed", [](const Scenario &s) { return s.seed; })
      .def_property_readonly("base_directory", [](const Scenario &s) { return s.base_directory; })
      .def("__repr__", [](const Scenario &s) { return "<chaostrack.Scenario " + s.name + ">"; });

  m.def("load_scenario", &scenarios::load_scenario, py::arg("path"));
  m.def("load_plugin", [](const std::string &path) { return predictor::load_plugin(path).types; });
  m.def("predictor_types", &predictor::predictor_types);

  py::class_<scenarios::Series>(m, "Series", "A run's samples: times, truth, measurements")
      .def_readonly("axes", &scenarios::Series::axes)
      .def_readonly("warnings", &scenarios::Series::warnings,
                    "What the run warns of, as chaostrack run prints them")
      .def_property_readonly("t",
                             [](const scenarios::Series &s) {
                               return py::array_t<double>(static_cast<py::ssize_t>(s.t.size()),
                                                          s.t.data());
                             })
      .def_readonly("truth", &scenarios::Series::truth)
      .def_property_readonly("truth_valid",
                             [](const scenarios::Series &s) { return mask(s.truth_valid); })
      .def_readonly("measured", &scenarios::Series::measured)
      .def_property_readonly("measured_valid",
                             [](const scenarios::Series &s) { return mask(s.measured_valid); });

  m.def(
      "simulate",
      [](const Scenario &s, std::optional<std::uint64_t> seed, std::optional<int> samples) {
        py::gil_scoped_release release;
        return scenarios::make_series(scenarios::resolve_seeds(s, options(seed, samples)),
                                      options(seed, samples));
      },
      py::arg("scenario"), py::arg("seed") = py::none(), py::arg("samples") = py::none(),
      "The truth and the sensor's measurements (missing ones: measured_valid false)");

  m.def(
      "sense",
      [](const Scenario &s, const std::vector<double> &t, const Eigen::MatrixXd &truth,
         std::optional<std::uint64_t> seed) {
        if (truth.cols() != 3 || truth.rows() != static_cast<Eigen::Index>(t.size()) ||
            t.size() < 2)
          throw std::invalid_argument(fmt::format(
              "sense needs t (n >= 2) and truth positions n x 3, got {} times and {} x {}",
              t.size(), truth.rows(), truth.cols()));
        sim::Trajectory trajectory;
        trajectory.t = t;
        trajectory.states = truth;
        py::gil_scoped_release release;
        const auto model = scenarios::sensor_model(scenarios::resolve_seeds(s, options(seed, {})),
                                                   t[1] - t[0], seed);
        const auto measured = sim::sense(model, trajectory);
        std::vector<double> times(measured.size());
        Eigen::MatrixXd positions = Eigen::MatrixXd::Zero(measured.size(), 3);
        std::vector<bool> valid(measured.size());
        for (std::size_t k = 0; k < measured.size(); ++k) {
          times[k] = measured[k].t;
          valid[k] = measured[k].valid;
          if (valid[k])
            positions.row(k) = measured[k].position.transpose();
        }
        py::gil_scoped_acquire gil;
        return py::make_tuple(py::array_t<double>(times.size(), times.data()), positions,
                              mask(valid));
      },
      py::arg("scenario"), py::arg("t"), py::arg("truth"), py::arg("seed") = py::none(),
      "The scenario's sensor applied to a truth of positions (n x 3): (t, measured, valid); "
      "missing samples are zero with valid false");

  py::class_<scenarios::HorizonRun>(m, "HorizonRun")
      .def_readonly("horizon", &scenarios::HorizonRun::horizon)
      .def_readonly("prediction", &scenarios::HorizonRun::prediction)
      .def_readonly("first_scored", &scenarios::HorizonRun::first_scored,
                    "The first sample scored at this horizon")
      .def_property_readonly("predicted",
                             [](const scenarios::HorizonRun &h) { return mask(h.predicted); });
  py::class_<scenarios::PredictorRun>(m, "PredictorRun")
      .def_readonly("name", &scenarios::PredictorRun::name)
      .def_readonly("type", &scenarios::PredictorRun::type)
      .def_readonly("horizons", &scenarios::PredictorRun::horizons)
      .def_readonly("unscored", &scenarios::PredictorRun::unscored,
                    "Why it scored no sample (the CLI fails such a run); empty if it scored")
      .def_readonly("component_labels", &scenarios::PredictorRun::component_labels,
                    "A mixture's members or an IMM's modes; empty for other predictors")
      .def_readonly("component_weights", &scenarios::PredictorRun::component_weights,
                    "Row k: the components' weights after the step on sample k")
      .def_property_readonly("component_weights_valid", [](const scenarios::PredictorRun &p) {
        return mask(p.component_weights_valid);
      });

  py::class_<scenarios::RunResult>(m, "RunResult")
      .def_readonly("series", &scenarios::RunResult::series)
      .def_readonly("predictors", &scenarios::RunResult::predictors)
      .def_readonly("horizons", &scenarios::RunResult::horizons)
      .def_readonly("resolved", &scenarios::RunResult::resolved)
      .def("unscored", &scenarios::RunResult::unscored,
           "Why each predictor that scored nothing did; the CLI fails a run with any")
      .def("metrics_json",
           [](const scenarios::RunResult &r) {
             const auto outcomes = scenarios::evaluate_expectations(r.resolved, r);
             return scenarios::metrics_json(r.resolved, r, scenarios::expectations_json(outcomes))
                 .dump();
           })
      .def(
          "expectations",
          [](const scenarios::RunResult &r) {
            py::list out;
            for (const auto &o : scenarios::evaluate_expectations(r.resolved, r)) {
              py::dict d;
              d["predictor"] = o.predictor;
              d["subject"] = o.subject;
              d["value"] = o.value ? py::cast(*o.value) : py::none();
              d["min"] = o.min ? py::cast(*o.min) : py::none();
              d["max"] = o.max ? py::cast(*o.max) : py::none();
              d["passed"] = o.passed;
              d["line"] = o.line;
              d["message"] = o.message;
              out.append(d);
            }
            return out;
          },
          "The scenario's expect: judged on this run, as chaostrack run judges them")
      .def(
          "write",
          [](const scenarios::RunResult &r, const std::filesystem::path &dir, bool plots,
             bool video) {
            py::gil_scoped_release release;
            const auto expectations =
                scenarios::expectations_json(scenarios::evaluate_expectations(r.resolved, r));
            scenarios::write_run_outputs(r.resolved, r, expectations, dir);
            if (plots)
              render::write_run_plots(r, dir);
            if (video)
              render::write_run_video(r, dir / "video.mp4");
            // Last, as chaostrack run writes it: it links the files that exist.
            report::write_run_report(
                {r.resolved.name, dir, scenarios::metrics_json(r.resolved, r, expectations)});
          },
          py::arg("directory"), py::arg("plots") = true, py::arg("video") = true);

  m.def(
      "register_predictor",
      [](const std::string &name, const py::object &cls, const std::vector<std::string> &keys,
         const std::string &summary) {
        auto *held = new py::object(cls); // as long as the registry: the process
        // Its keyword defaults (numbers, flags, text), so that the parameters
        // in force in metrics.json list them too.
        predictor::Parameters defaults;
        try {
          const py::module_ inspect = py::module_::import("inspect");
          const py::object empty = inspect.attr("Parameter").attr("empty");
          const py::object signature = inspect.attr("signature")(cls).attr("parameters");
          for (const auto &key : keys) {
            if (!signature.contains(py::str(key)))
              continue;
            const py::object d = signature[py::str(key)].attr("default");
            if (d.is(empty) || d.is_none())
              continue;
            if (py::isinstance<py::bool_>(d))
              defaults.set(key, d.cast<bool>());
            else if (py::isinstance<py::int_>(d) || py::isinstance<py::float_>(d))
              defaults.set(key, d.cast<double>());
            else if (py::isinstance<py::str>(d))
              defaults.set(key, d.cast<std::string>());
          }
        } catch (const py::error_already_set &) {
          // no signature to read (a builtin): its parameters are those given
        }
        predictor::register_predictor_type(
            name, keys,
            predictor::WholeFactory([held, name](const predictor::Parameters &p, int dimension) {
              py::gil_scoped_acquire gil;
              py::dict kwargs;
              for (const auto &[key, v] : p.values())
                kwargs[py::str(key)] = value(v);
              try {
                return std::make_unique<python::PythonPredictor>((*held)(**kwargs), dimension,
                                                                 name);
              } catch (const py::error_already_set &e) {
                throw std::invalid_argument(python::python_error_line(e));
              }
            }),
            summary.empty() ? "a Python predictor" : summary, defaults);
      },
      py::arg("name"), py::arg("cls"), py::arg("parameters") = std::vector<std::string>{},
      py::arg("summary") = "",
      "`type: NAME` in files and dicts makes cls(**parameters); parameters: the keys it takes");

  m.def(
      "sweep",
      [](const std::filesystem::path &file, const std::filesystem::path &out, int threads) {
        const auto sweep = scenarios::load_sweep(file);
        scenarios::SweepSummary summary;
        {
          py::gil_scoped_release release;
          std::filesystem::create_directories(out);
          scenarios::SweepResults results(out / "results.jsonl", sweep);
          scenarios::SweepRunOptions o;
          o.threads = threads;
          scenarios::run_sweep(sweep, results, o);
          summary = scenarios::summarise_sweep(sweep, results.results());
          scenarios::write_sweep_summary(summary, out);
          // What chaostrack sweep writes beside them: the plots, and, once
          // every case is done, the expectations with index.html.
          render::write_sweep_plots(summary, out);
          report::write_folder_index(
              out,
              {sweep.name,
               sweep.description,
               {"summary.csv"},
               summary.completed == summary.cases
                   ? scenarios::expectations_json(scenarios::evaluate_expectations(sweep, summary))
                   : nlohmann::json::array()});
        }
        return summary_dict(summary);
      },
      py::arg("path"), py::arg("out"), py::arg("threads") = 0);

  m.def(
      "tune",
      [](const Scenario &scenario, const py::object &predictor,
         const std::vector<std::string> &params, const std::string &objective,
         const std::vector<std::uint64_t> &train_seeds,
         const std::vector<std::uint64_t> &test_seeds, double split, const std::string &algorithm,
         int budget, const std::map<std::string, std::pair<double, double>> &bounds) {
        scenarios::TuneSettings t;
        t.predictor =
            py::isinstance<py::str>(predictor)
                ? scenarios::parse_predictor_spec(predictor.cast<std::string>(), "predictor")
                : scenarios::parse_predictor_spec(python::python_to_yaml(predictor), "predictor");
        t.params = params;
        t.objective = objective;
        t.train_seeds = train_seeds;
        t.test_seeds = test_seeds;
        t.split = split;
        t.algorithm = algorithm;
        t.budget = budget;
        t.bounds = bounds;
        std::string json;
        {
          py::gil_scoped_release release;
          json = scenarios::tune_json(scenarios::tune(scenario, t), t);
        }
        return json;
      },
      py::arg("scenario"), py::arg("predictor"), py::arg("params"), py::arg("objective"),
      py::arg("train_seeds"), py::arg("test_seeds"), py::arg("split"), py::arg("algorithm"),
      py::arg("budget"), py::arg("bounds"));

  m.def(
      "run",
      [](const Scenario &given, std::optional<std::uint64_t> seed,
         std::optional<py::list> predictors, std::optional<int> samples) {
        Scenario s = given;
        python::HeldObjects held; // released on return or throw, the GIL held again
        std::vector<std::string> dropped;
        if (predictors) {
          replace_predictors(s, *predictors, held);
          dropped = keep_applicable_expectations(s);
        }
        if (s.tracker) { // each track its own instance: a type, never one object for all
          for (const auto &p : s.predictors)
            if (p.type == "python")
              throw py::type_error("a tracker builds a predictor per track: give it a registered "
                                   "type ({'type': ...}; chaostrack.register_predictor), not a "
                                   "Predictor object");
          scenarios::TrackingResult tracked;
          {
            py::gil_scoped_release release;
            tracked = scenarios::run_tracking(s, options(seed, samples));
          }
          return py::cast(std::move(tracked));
        }
        scenarios::RunResult result;
        {
          py::gil_scoped_release release;
          result = scenarios::run_scenario(s, options(seed, samples));
        }
        for (auto &d : dropped)
          result.series.warnings.push_back(std::move(d));
        return py::cast(std::move(result));
      },
      py::arg("scenario"), py::arg("seed") = py::none(), py::arg("predictors") = py::none(),
      py::arg("samples") = py::none());
}
