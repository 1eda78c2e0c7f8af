#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/run_render.hpp"

#include <opencv2/imgproc.hpp>

#include <fmt/format.h>

#include <algorithm>

namespace chaostrack::render {

using scenarios::RunResult;

namespace {
// A spec's parameters but those that name or seed it.
predictor::Parameters configuration(const predictor::Parameters &p) {
  predictor::Parameters out;
  for (const auto &[key, value] : p.values())
    if (key != "type" && key != "label" && key != "seed")
      out.set(key, value);
  return out;
}
} // namespace

cv::Scalar component_colour(const RunResult &r, const scenarios::PredictorRun &owner,
                            std::size_t c) {
  const auto &label = owner.component_labels.at(c);
  const auto members = owner.parameters.specs("members"); // a mixture's, in order
  for (std::size_t p = 0; p < r.predictors.size(); ++p) {
    const auto &q = r.predictors[p];
    if (q.name != label)
      continue;
    if (c < members.size() && (members[c].text("type", "") != q.type ||
                               !(configuration(members[c]) == configuration(q.parameters))))
      continue; // the same name, configured otherwise
    return predictor_colour(p);
  }
  return predictor_colour(r.predictors.size() + c); // none of the run's predictors' colours
}

cv::Mat component_weight_plot(const RunResult &r, cv::Size panel) {
  std::vector<std::size_t> weighted;
  for (std::size_t p = 0; p < r.predictors.size(); ++p)
    if (r.predictors[p].has_components())
      weighted.push_back(p);
  const int rows = static_cast<int>(std::max<std::size_t>(weighted.size(), 1));
  cv::Mat image(cv::Size(panel.width, panel.height * rows), CV_8UC3, cv::Scalar(255, 255, 255));
  const auto &t = r.series.t;
  // Every panel's axes as wide as the narrowest (legend_beside's column for
  // the widest label): their time axes line up.
  int widest = 0;
  for (std::size_t p : weighted)
    for (const auto &label : r.predictors[p].component_labels)
      widest = std::max(widest, text_width(label, 0.42));
  const int axes_width = panel.width - (std::min(widest, panel.width / 3) + 48);
  for (std::size_t i = 0; i < weighted.size(); ++i) {
    const auto &run = r.predictors[weighted[i]];
    std::vector<std::pair<std::string, cv::Scalar>> entries;
    for (std::size_t c = 0; c < run.component_labels.size(); ++c)
      entries.emplace_back(run.component_labels[c], component_colour(r, run, c));
    const cv::Rect area = legend_beside(
        image, {0, static_cast<int>(i) * panel.height, panel.width, panel.height}, entries);
    const Axes axes({area.x, area.y, std::min(area.width, axes_width), area.height}, data_range(t),
                    {-0.02, 1.02});
    axes.frame(image,
               fmt::format("{}{}: weights of its {} after each sample",
                           i == 0 ? r.scenario + ", " : std::string(), run.name,
                           run.type == "imm" ? "modes" : "components"),
               i + 1 == weighted.size() ? "t (s)" : "", "weight");
    for (std::size_t c = 0; c < run.component_labels.size(); ++c) {
      std::vector<double> w(t.size());
      for (std::size_t k = 0; k < t.size(); ++k)
        w[k] = run.component_weights(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(c));
      axes.line(image, t, w, entries[c].second, 2, &run.component_weights_valid);
    }
  }
  return image;
}

} // namespace chaostrack::render
