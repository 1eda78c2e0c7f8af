// A tracker's run in Python: its metrics (metrics.json's), expectations,
// tracks, detections and GOSPA per scan as numpy arrays, and its outputs.
#include "define_module.hpp"

#include "chaostrack/render/tracking_plots.hpp"
#include "chaostrack/scenarios/expectations/expectations.hpp"
#include "chaostrack/scenarios/run/tracking_outputs.hpp"
#include "chaostrack/scenarios/run/tracking_run.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>

namespace py = pybind11;
using chaostrack::scenarios::TrackingResult;

namespace {

const chaostrack::scenarios::TrackerRun &tracker_of(const TrackingResult &r,
                                                    const std::string &name) {
  for (const auto &t : r.trackers)
    if (t.name == name)
      return t;
  std::string names;
  for (const auto &t : r.trackers)
    names += (names.empty() ? "" : ", ") + t.name;
  throw py::key_error("no tracker " + name + " in this run; its trackers: " + names);
}

py::array_t<double> rows3(const std::vector<Eigen::Vector3d> &v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int c = 0; c < 3; ++c)
      a.mutable_at(i, c) = v[i][c];
  return a;
}

} // namespace

void chaostrack::python::define_tracking(py::module_ &m) {
  py::class_<TrackingResult>(m, "TrackingResult")
      .def_property_readonly("trackers",
                             [](const TrackingResult &r) {
                               std::vector<std::string> names;
                               for (const auto &t : r.trackers)
                                 names.push_back(t.name);
                               return names;
                             })
      .def_readonly("horizons", &TrackingResult::horizons)
      .def_readonly("interval", &TrackingResult::interval)
      .def("metrics_json",
           [](const TrackingResult &r) {
             const auto outcomes = scenarios::evaluate_expectations(r.resolved, r);
             return scenarios::tracking_json(r, scenarios::expectations_json(outcomes)).dump();
           })
      .def("expectations_json",
           [](const TrackingResult &r) {
             return scenarios::expectations_json(scenarios::evaluate_expectations(r.resolved, r))
                 .dump();
           })
      .def(
          "tracks",
          [](const TrackingResult &r, const std::string &name) {
            const auto &t = tracker_of(r, name);
            std::vector<double> time;
            std::vector<long> id;
            std::vector<bool> confirmed, hit;
            std::vector<Eigen::Vector3d> estimate;
            std::vector<std::string> target;
            for (std::size_t k = 0; k < t.tracks.size(); ++k)
              for (const auto &s : t.tracks[k]) {
                time.push_back(r.scans[k].t);
                id.push_back(s.id);
                confirmed.push_back(s.confirmed);
                hit.push_back(s.hit);
                estimate.push_back(s.estimate);
                target.push_back(s.target >= 0 ? r.truths[static_cast<std::size_t>(s.target)].id
                                               : std::string());
              }
            py::dict d;
            d["t"] = py::array_t<double>(static_cast<py::ssize_t>(time.size()), time.data());
            d["track"] = py::array_t<long>(static_cast<py::ssize_t>(id.size()), id.data());
            d["confirmed"] = py::cast(confirmed);
            d["hit"] = py::cast(hit);
            d["estimate"] = rows3(estimate);
            d["target"] = py::cast(target);
            return d;
          },
          py::arg("tracker"),
          "Every track after every scan: t, track id, confirmed, hit, estimate (n x 3), the "
          "target GOSPA assigned it to ('' none)")
      .def("detections",
           [](const TrackingResult &r) {
             std::vector<double> time;
             std::vector<Eigen::Vector3d> position;
             std::vector<std::string> origin;
             for (const auto &s : r.scans)
               for (const auto &d : s.detections) {
                 time.push_back(s.t);
                 position.push_back(d.position);
                 origin.push_back(d.origin);
               }
             py::dict d;
             d["t"] = py::array_t<double>(static_cast<py::ssize_t>(time.size()), time.data());
             d["position"] = rows3(position);
             d["origin"] = py::cast(origin);
             return d;
           })
      .def(
          "gospa",
          [](const TrackingResult &r, const std::string &name) {
            const auto &t = tracker_of(r, name);
            std::vector<double> time, distance, localisation, missed, false_, ospa;
            for (std::size_t k = 0; k < t.gospa.size(); ++k) {
              time.push_back(r.scans[k].t);
              distance.push_back(t.gospa[k].distance);
              localisation.push_back(t.gospa[k].localisation);
              missed.push_back(t.gospa[k].missed);
              false_.push_back(t.gospa[k].false_);
              ospa.push_back(t.ospa[k]);
            }
            py::dict d;
            for (const auto &[key, v] : std::vector<std::pair<const char *, std::vector<double> *>>{
                     {"t", &time},
                     {"gospa", &distance},
                     {"localisation", &localisation},
                     {"missed", &missed},
                     {"false", &false_},
                     {"ospa", &ospa}})
              d[key] = py::array_t<double>(static_cast<py::ssize_t>(v->size()), v->data());
            return d;
          },
          py::arg("tracker"), "GOSPA per scan with its parts (of d^p) and OSPA")
      .def(
          "write",
          [](const TrackingResult &r, const std::filesystem::path &dir, bool plots) {
            py::gil_scoped_release release;
            const auto expectations =
                scenarios::expectations_json(scenarios::evaluate_expectations(r.resolved, r));
            scenarios::write_tracking_outputs(r, dir, expectations);
            if (plots)
              render::write_tracking_plots(r, dir);
          },
          py::arg("directory"), py::arg("plots") = true);
}
