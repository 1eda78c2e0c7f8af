// Off-screen plots and videos: tick choice, pixel placement, read-back.
#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/run_render.hpp"
#include "chaostrack/render/sweep_plots.hpp"
#include "chaostrack/render/video_frames.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/runner.hpp"

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>

using namespace chaostrack;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string &name) {
  const auto dir = fs::temp_directory_path() / ("chaostrack_render_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

scenarios::RunResult short_run(int samples) {
  const auto sc =
      scenarios::load_scenario(chaostrack::test::shipped_scenarios() / "turn-30-noisy.yaml");
  scenarios::RunOptions o;
  o.max_samples = samples;
  return scenarios::run_scenario(sc, o);
}

TEST(Plot, NiceTicks) {
  EXPECT_EQ(render::nice_ticks(0, 10), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(render::nice_ticks(-1, 1, 5), (std::vector<double>{-1, -0.5, 0, 0.5, 1}));
  const auto t = render::nice_ticks(0.13, 0.87);
  ASSERT_GE(t.size(), 3u);
  EXPECT_NEAR(t[1] - t[0], 0.2, 1e-12); // a raw step of 0.148 rounds up to 0.2
  EXPECT_GE(t.front(), 0.13);
  EXPECT_LE(t.back(), 0.87);
  EXPECT_EQ(render::format_tick(2.5, 0.5), "2.5");
}

TEST(Plot, AxesMapTheRangeOntoTheBox) {
  const render::Axes axes({0, 0, 400, 300}, {0, 10}, {-5, 5});
  const auto &b = axes.box();
  const auto lo = axes.to_pixel(0, -5), hi = axes.to_pixel(10, 5);
  EXPECT_DOUBLE_EQ(lo.x, b.x);
  EXPECT_DOUBLE_EQ(lo.y, b.y + b.height - 1);
  EXPECT_DOUBLE_EQ(hi.x, b.x + b.width - 1);
  EXPECT_DOUBLE_EQ(hi.y, b.y);
}

TEST(Plot, APlottedSeriesLandsOnTheExpectedPixelsOfAPng) {
  cv::Mat image(300, 400, CV_8UC3, cv::Scalar(255, 255, 255));
  const render::Axes axes({0, 0, 400, 300}, {0, 1}, {0, 1});
  const cv::Scalar red(0, 0, 255);
  axes.line(image, {0.1, 0.9}, {0.25, 0.25}, red, 1);
  axes.points(image, {0.5}, {0.75}, red, 3);
  const auto dir = temp_dir("png");
  render::write_png(dir / "p.png", image);
  const cv::Mat back = cv::imread((dir / "p.png").string());
  ASSERT_EQ(back.size(), image.size());
  const auto at = [&](double x, double y) {
    const auto p = axes.to_pixel(x, y);
    return back.at<cv::Vec3b>(static_cast<int>(std::lround(p.y)),
                              static_cast<int>(std::lround(p.x)));
  };
  // Anti-aliased: a pixel on the line is red with a little grey, off it white.
  const auto red_ish = [](const cv::Vec3b &v) { return v[2] > 230 && v[0] < 60 && v[1] < 60; };
  const auto white = [](const cv::Vec3b &v) { return v[0] > 245 && v[1] > 245 && v[2] > 245; };
  EXPECT_TRUE(red_ish(at(0.5, 0.25))) << at(0.5, 0.25); // on the line
  EXPECT_TRUE(red_ish(at(0.3, 0.25))) << at(0.3, 0.25);
  EXPECT_TRUE(red_ish(at(0.5, 0.75))) << at(0.5, 0.75); // the point's centre
  EXPECT_TRUE(white(at(0.5, 0.40))) << at(0.5, 0.40);   // well off the line
  EXPECT_TRUE(white(at(0.95, 0.25))) << at(0.95, 0.25); // past its end
  EXPECT_FALSE(fs::exists(dir / "p.partial.png"));
}

// Pixels of `image` within 30 (per channel) of `colour`, outside the legend
// (drawn at the top right, one short line per predictor).
int pixels_of(const cv::Mat &image, const cv::Scalar &colour, int legend_rows = 0) {
  const cv::Rect legend(image.cols - 230, 30, 230, 20 + 18 * legend_rows);
  int n = 0;
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      if (legend_rows > 0 && legend.contains({x, y}))
        continue;
      const auto v = image.at<cv::Vec3b>(y, x);
      if (std::abs(v[0] - colour[0]) <= 30 && std::abs(v[1] - colour[1]) <= 30 &&
          std::abs(v[2] - colour[2]) <= 30)
        ++n;
    }
  return n;
}

// Vertical extent (rows) of a colour's pixels inside rows [top, bottom).
int extent_of(const cv::Mat &image, const cv::Scalar &colour, int top, int bottom) {
  int lo = image.rows, hi = -1;
  for (int y = top; y < bottom; ++y)
    for (int x = 0; x < image.cols - 230; ++x) { // left of the legend
      const auto v = image.at<cv::Vec3b>(y, x);
      if (std::abs(v[0] - colour[0]) <= 20 && std::abs(v[1] - colour[1]) <= 20 &&
          std::abs(v[2] - colour[2]) <= 20) {
        lo = std::min(lo, y);
        hi = std::max(hi, y);
      }
    }
  return hi < 0 ? 0 : hi - lo + 1;
}

TEST(RunPlots, WritesEveryPlotWithEveryPredictorInItsColour) {
  auto sc = scenarios::load_scenario(chaostrack::test::shipped_scenarios() / "turn-30-noisy.yaml");
  sc.metrics.horizons = {5, 25};
  scenarios::RunOptions o;
  o.max_samples = 80;
  const auto r = scenarios::run_scenario(sc, o);
  const auto dir = temp_dir("plots");
  const auto files = render::write_run_plots(r, dir);
  ASSERT_EQ(files.size(), 7u);
  EXPECT_EQ(files[4].filename(), "horizon_errors.png");
  EXPECT_EQ(files[5].filename(), "nees.png");
  EXPECT_EQ(files[6].filename(), "weights.png"); // the IMM's modes
  const int n = static_cast<int>(r.predictors.size());
  // Persistence states no covariance: its calibrated region is no Gaussian,
  // so nees.png leaves it out (its coverage and sharpness are in the tables).
  ASSERT_EQ(r.predictors[0].type, "persistence");
  ASSERT_TRUE(r.predictors[0].next().calibrated_consistency);
  ASSERT_FALSE(r.predictors[0].next().consistency);
  for (const auto &f : files) {
    SCOPED_TRACE(f.string());
    const cv::Mat m = cv::imread(f.string());
    ASSERT_FALSE(m.empty());
    EXPECT_GT(m.cols, 500);
    // Drawn, not only named in the legend: a blank plot or a missing series fails.
    if (f.filename() == "weights.png") { // the modes, in the colours after the predictors'
      for (int c = 0; c < 2; ++c)
        EXPECT_GT(pixels_of(m, render::predictor_colour(n + c), n + 2), 40) << "mode " << c;
      continue;
    }
    for (int p = 0; p < n; ++p) {
      const bool gaussian = r.predictors[p].next().consistency.has_value();
      if (f.filename() == "nees.png" && !gaussian)
        EXPECT_LT(pixels_of(m, render::predictor_colour(p), n), 40) << r.predictors[p].name;
      else
        EXPECT_GT(pixels_of(m, render::predictor_colour(p), n), 40) << r.predictors[p].name;
    }
  }
  const cv::Mat trajectory = cv::imread((dir / "trajectory.png").string());
  EXPECT_GT(pixels_of(trajectory, render::truth_colour(), n), 500);       // the true track
  EXPECT_GT(pixels_of(trajectory, render::measurement_colour(), n), 100); // the measurements
}

TEST(RunPlots, ErrorsAreDrawnWhereTheirSizeSaysOnASharedAxis) {
  // The noise-free 30-degree turn: along x, persistence's error swings over
  // +-6 m and the IMM's stays within 0.3 m; on the panel's common axis the
  // persistence line spans many times the rows the IMM's does.
  auto sc = scenarios::load_scenario(chaostrack::test::shipped_scenarios() / "turn-30.yaml");
  scenarios::RunOptions o;
  o.max_samples = 150;
  const auto r = scenarios::run_scenario(sc, o);
  ASSERT_EQ(r.predictors[0].type, "persistence");
  ASSERT_EQ(r.predictors[3].type, "imm");
  const cv::Mat m = render::error_plot(r, {1400, 900});
  const int panel = 900 / 3; // x, y, z stacked
  const int persistence = extent_of(m, render::predictor_colour(0), 0, panel);
  const int imm = extent_of(m, render::predictor_colour(3), 0, panel);
  EXPECT_GT(persistence, 100);
  EXPECT_LT(imm * 5, persistence);
}

TEST(RunVideo, ReadsBackWithTheExpectedFrameCountAndSize) {
  const auto r = short_run(45);
  const auto dir = temp_dir("video");
  render::VideoOptions o;
  o.width = 640;
  o.height = 360;
  const auto report = render::write_run_video(r, dir / "v.mp4", o);
  EXPECT_EQ(report.frames, 45);
  EXPECT_TRUE(report.codec == "avc1" || report.codec == "mp4v");
  cv::VideoCapture in((dir / "v.mp4").string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(in.isOpened());
  cv::Mat frame, last;
  int frames = 0;
  // Each decoded frame is the frame drawn for its sample (within the
  // compression's few levels), and nearer to it than to its neighbours'.
  render::VideoFrames drawn(r, {640, 360});
  cv::Mat expected, neighbour;
  const auto difference = [](const cv::Mat &a, const cv::Mat &b) {
    const cv::Scalar d = cv::mean(cv::abs(a - b) + cv::abs(b - a));
    return (d[0] + d[1] + d[2]) / 3;
  };
  while (in.read(frame)) {
    EXPECT_EQ(frame.cols, 640);
    EXPECT_EQ(frame.rows, 360);
    const auto k = static_cast<std::size_t>(frames);
    drawn.draw(k, expected);
    const double own = difference(frame, expected);
    EXPECT_LT(own, 3.0) << "frame " << k;
    for (std::size_t other : {k - 1, k + 1})
      if (other < drawn.count()) {
        drawn.draw(other, neighbour);
        EXPECT_LT(own, difference(frame, neighbour)) << "frame " << k << " vs " << other;
      }
    last = frame.clone();
    ++frames;
  }
  EXPECT_EQ(frames, 45);
  // The last frame shows the true track and every predictor's error trace
  // and marker in its colour (compressed: within 30 per channel).
  ASSERT_FALSE(last.empty());
  EXPECT_GT(pixels_of(last, render::truth_colour()), 200);
  for (std::size_t p = 0; p < r.predictors.size(); ++p)
    EXPECT_GT(pixels_of(last, render::predictor_colour(p)), 30) << r.predictors[p].name;
  for (const auto &e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), "v.mp4") << "left behind: " << e.path();
}

// A predictor with a covariance gets its 95 % ellipse around the predicted
// point: blown up to be seen, it adds pixels of the predictor's colour.
TEST(RunVideo, DrawsThePredictedEllipseWhereACovarianceIsGiven) {
  auto r = short_run(40);
  ASSERT_EQ(r.predictors[1].type, "cv-kalman");
  r.predictors = {r.predictors[1]};
  // Its own covariance: the 95 % ellipse (about 2.5 sd) is inside the window.
  const auto frame = [&](const scenarios::RunResult &run) {
    render::VideoFrames frames(run, {640, 360});
    cv::Mat m;
    frames.draw(35, m);
    return m;
  };
  const cv::Mat with = frame(r);
  r.predictors[0].next().covariance_valid.assign(r.series.size(), false);
  const cv::Mat without = frame(r);
  const int a = pixels_of(with, render::predictor_colour(0)),
            b = pixels_of(without, render::predictor_colour(0));
  EXPECT_GT(a, b + 40) << a << " vs " << b;
  RecordProperty("pixels", std::to_string(a) + " vs " + std::to_string(b));
}

TEST(RunVideo, BadOptionsAndAMissingDirectoryAreClearErrors) {
  const auto r = short_run(30);
  render::VideoOptions o;
  o.width = 321;
  EXPECT_THROW(render::write_run_video(r, "/tmp/x.mp4", o), std::invalid_argument);
  o = {};
  o.fps = 0;
  EXPECT_THROW(render::write_run_video(r, "/tmp/x.mp4", o), std::invalid_argument);
  o = {};
  o.preset = "fastest";
  try {
    o.validate();
    FAIL();
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("got 'fastest'"), std::string::npos) << e.what();
  }
  o = {};
  o.crf = 52;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  try {
    render::write_run_video(r, "/nonexistent_chaostrack/v.mp4", {});
    FAIL();
  } catch (const std::runtime_error &e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
}

// Sweep plots: one RMSE and one largest-error panel per scenario and
// setting, each predictor's line in its palette colour.
TEST(SweepPlots, OnePairOfPanelsPerSettingWithEveryPredictor) {
  using namespace chaostrack::scenarios;
  SweepSummary summary;
  for (int p = 0; p < 2; ++p)
    for (std::optional<double> dropout : {std::optional<double>(0.0), std::optional<double>(0.1)}) {
      SweepCurve c;
      c.scenario = "uav";
      c.predictor = p == 0 ? "a" : "b";
      c.dropout = dropout;
      for (double sigma : {0.0, 0.5, 2.0}) {
        SweepPoint pt;
        pt.sigma = sigma;
        pt.runs = 3;
        pt.rmse_median = (p + 1) * (sigma + 0.1);
        pt.rmse_p10 = 0.8 * pt.rmse_median;
        pt.rmse_p90 = 1.2 * pt.rmse_median;
        pt.max_median = pt.rmse_p90;
        pt.max_p10 = pt.rmse_median;
        pt.max_p90 = 2 * pt.rmse_median;
        c.points.push_back(pt);
      }
      summary.curves.push_back(c);
    }
  const auto dir = std::filesystem::temp_directory_path() / "chaostrack_sweep_plots";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto files = chaostrack::render::write_sweep_plots(summary, dir);
  ASSERT_EQ(files.size(), 4u);
  EXPECT_EQ(files[0].filename(), "uav-dropout-0-rmse.png");
  EXPECT_EQ(files[3].filename(), "uav-dropout-0.1-max.png");
  for (const auto &f : files) {
    const cv::Mat m = cv::imread(f.string());
    ASSERT_EQ(m.cols, 900);
    ASSERT_EQ(m.rows, 600);
    for (std::size_t i = 0; i < 2; ++i) { // both predictors drawn in their colours
      const cv::Scalar c = chaostrack::render::predictor_colour(i);
      cv::Mat mask;
      cv::inRange(m, c - cv::Scalar(2, 2, 2), c + cv::Scalar(2, 2, 2), mask);
      EXPECT_GT(cv::countNonZero(mask), 200) << f << " predictor " << i;
    }
  }
  std::filesystem::remove_all(dir);
}

} // namespace

// Up to 12 predictors each get a colour of their own, and none is the
// measurements' grey or the truth's black (a distance in BGR of at least 60).
TEST(Render, TwelvePredictorColoursAreDistinctFromEachOtherAndTheMeasurements) {
  using chaostrack::render::predictor_colour;
  auto distance = [](const cv::Scalar &a, const cv::Scalar &b) { return cv::norm(a - b); };
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_GE(distance(predictor_colour(i), chaostrack::render::measurement_colour()), 60) << i;
    EXPECT_GE(distance(predictor_colour(i), chaostrack::render::truth_colour()), 60) << i;
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_GE(distance(predictor_colour(i), predictor_colour(j)), 60) << i << " " << j;
  }
}

namespace {

// Noise-free flight along x at 30 m/s, `count` predictors (labels of
// various lengths), 60 samples of 0.2 s.
scenarios::RunResult line_run(int count) {
  std::string predictors;
  for (int i = 0; i < count; ++i)
    predictors += fmt::format("{}{{type: persistence, label: {}}}", i ? ", " : "",
                              i % 3 ? fmt::format("p{}", i)
                                    : fmt::format("a-rather-long-predictor-name-{}", i));
  const auto sc = scenarios::parse_scenario(
      "name: line\nsource: {type: kinematic, model: cv, process_noise: 0, position: [0, 0, "
      "1000], velocity: [30, 0, 0]}\nsampling: {interval: 0.2, samples: 60}\npredictors: [" +
          predictors + "]\noutputs: {plots: false, video: false}\n",
      "line.yaml");
  return scenarios::run_scenario(sc);
}

// Gives predictor p components with these labels, weighing them `w` at every
// sample but the first (none stated there).
void give_components(scenarios::RunResult &r, std::size_t p, std::vector<std::string> labels,
                     const Eigen::RowVectorXd &w) {
  auto &run = r.predictors[p];
  run.component_labels = std::move(labels);
  const auto n = static_cast<Eigen::Index>(r.series.size());
  run.component_weights = w.replicate(n, 1);
  run.component_weights.row(0).setZero();
  run.component_weights_valid.assign(r.series.size(), true);
  run.component_weights_valid[0] = false;
}

// line_run(count) with two predictors that weigh components (labels long and short).
scenarios::RunResult weighed_line_run(int count = 12) {
  auto r = line_run(count);
  give_components(r, 0,
                  {"a-member-with-a-long-name-0", "m1", "another-long-member-name-2", "m3", "m4"},
                  (Eigen::RowVectorXd(5) << 0.5, 0.2, 0.15, 0.1, 0.05).finished());
  give_components(r, 4, {"cv", "ct", "ca"}, Eigen::RowVector3d(0.6, 0.3, 0.1));
  return r;
}

// Pixels within `radius` of `at` that have exactly `colour`, and their centroid.
std::pair<int, cv::Point2d> blob(const cv::Mat &m, const cv::Scalar &colour, cv::Point2d at,
                                 double radius) {
  int n = 0;
  cv::Point2d sum(0, 0);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const auto &px = m.at<cv::Vec3b>(y, x);
      if (std::hypot(x - at.x, y - at.y) <= radius && px[0] == colour[0] && px[1] == colour[1] &&
          px[2] == colour[2]) {
        ++n;
        sum += cv::Point2d(x, y);
      }
    }
  return {n, n ? sum / n : sum};
}

} // namespace

// A predictor that misses by 2 m (south) and one by 1.5 m (east): the window
// is 5 m to each edge (the 1-2-5 step at or above 2 m / 0.6), so 2 m is
// 2 / 5 of half the box, and each point sits that many pixels from the truth
// at the box's centre.
TEST(VideoFrames, TheFollowViewShowsEachMissAtItsScale) {
  auto r = line_run(2);
  for (int k = 0; k < r.series.truth.rows(); ++k) {
    r.predictors[0].next().prediction.row(k) = r.series.truth.row(k) + Eigen::RowVector3d(0, -2, 0);
    r.predictors[1].next().prediction.row(k) =
        r.series.truth.row(k) + Eigen::RowVector3d(1.5, 0, 0);
  }
  for (const cv::Size size : {cv::Size(1280, 720), cv::Size(640, 360)}) {
    render::VideoFrames frames(r, size);
    cv::Mat m;
    frames.draw(30, m);
    const auto f = frames.follow_window(30);
    EXPECT_EQ(f.half_width, 5.0);
    EXPECT_EQ(f.box.width, f.box.height);
    EXPECT_TRUE((f.box & frames.layout().follow) == f.box);
    const double ppm = 0.5 * (f.box.width - 1) / 5.0;
    const cv::Point2d centre(f.box.x + 0.5 * (f.box.width - 1), f.box.y + 0.5 * (f.box.height - 1));
    const auto [n0, c0] = blob(m, render::predictor_colour(0), centre + cv::Point2d(0, 2 * ppm), 7);
    EXPECT_GT(n0, 50) << size; // a filled disk of radius 5
    EXPECT_NEAR(c0.x, centre.x, 1.0) << size;
    EXPECT_NEAR(c0.y, centre.y + 2 * ppm, 1.0) << size; // south is down
    const auto [n1, c1] =
        blob(m, render::predictor_colour(1), centre + cv::Point2d(1.5 * ppm, 0), 7);
    EXPECT_GT(n1, 40) << size;
    EXPECT_NEAR(c1.x, centre.x + 1.5 * ppm, 1.0) << size;
    EXPECT_NEAR(c1.y, centre.y, 1.0) << size;
    EXPECT_GT(2 * ppm, 0.19 * f.box.width) << "a 2 m miss is a sizeable part of the view";
  }
}

// The error trace draws each sample's 3-D error where it belongs: errors of
// 0.1 x 3^(k mod 4) m (a jump of half a decade each step), recomputed from the
// predictions and the truth; at each sample's column of the trace panel the
// predictor's line passes within a pixel of that error's height.
TEST(VideoFrames, TheErrorTraceDrawsEachSamplesErrorAtItsHeight) {
  auto r = line_run(1);
  auto &next = r.predictors[0].next();
  const auto n = r.series.truth.rows();
  std::vector<double> logs;
  for (Eigen::Index k = 0; k < n; ++k) {
    next.predicted[k] = k > 0;
    next.prediction.row(k) =
        r.series.truth.row(k) + Eigen::RowVector3d(0, 0, 0.1 * std::pow(3.0, k % 4));
    if (next.predicted[k])
      logs.push_back(std::log10((next.prediction.row(k) - r.series.truth.row(k)).norm()));
  }
  render::VideoFrames frames(r, {1280, 720});
  cv::Mat m;
  const std::size_t k = 50;
  frames.draw(k, m);
  const auto &s = r.series;
  const double dt = (s.t.back() - s.t.front()) / (n - 1);
  const render::Axes trace(frames.layout().trace, {s.t[k] - 100 * dt, s.t[k] + 1e-9},
                           render::data_range(logs));
  const cv::Scalar c = render::predictor_colour(0);
  int near = 0, checked = 0;
  for (std::size_t j = 5; j <= k; ++j) {
    const double e = (next.prediction.row(j) - s.truth.row(j)).norm();
    const auto at = trace.to_pixel(s.t[j], std::log10(e));
    const int x = static_cast<int>(std::lround(at.x));
    double best = 1e9;
    for (int y = trace.box().y; y < trace.box().y + trace.box().height; ++y) {
      const auto &px = m.at<cv::Vec3b>(y, x);
      if (std::abs(px[0] - c[0]) + std::abs(px[1] - c[1]) + std::abs(px[2] - c[2]) < 90)
        best = std::min(best, std::abs(y - at.y));
    }
    ++checked;
    near += best <= 1.5;
  }
  EXPECT_EQ(near, checked);
}

// The RMSE list is the metrics' 3-D RMSE so far: nothing before the first
// scored sample (the warm-up is traced, not scored), a hand sum of squared
// errors from there at a middle frame, and metrics.json's value at the last.
TEST(VideoFrames, TheRunningRmseIsTheMetricsRmseOverTheScoredSamples) {
  const auto r = short_run(120);
  const render::VideoFrames frames(r, {1280, 720});
  const auto &s = r.series;
  for (std::size_t p = 0; p < r.predictors.size(); ++p) {
    const auto &next = r.predictors[p].next();
    const auto first = static_cast<std::size_t>(next.first_scored);
    ASSERT_GT(first, 1u);
    EXPECT_TRUE(std::isnan(frames.running_rmse(p, first - 1))) << r.predictors[p].name;
    const std::size_t k = 70;
    double sum = 0;
    int n = 0;
    for (std::size_t j = first; j <= k; ++j)
      if (next.predicted[j] && s.truth_valid[j]) {
        sum += (next.prediction.row(j) - s.truth.row(j)).squaredNorm();
        ++n;
      }
    EXPECT_NEAR(frames.running_rmse(p, k), std::sqrt(sum / n), 1e-12) << r.predictors[p].name;
    EXPECT_NEAR(frames.running_rmse(p, s.size() - 1), next.against_truth.rmse_3d, 1e-12)
        << r.predictors[p].name;
  }
}

TEST(VideoFrames, TheOverviewHasEqualAspect) {
  const auto r = short_run(60);
  render::VideoFrames frames(r, {1280, 720});
  const auto &ax = frames.overview();
  const auto o = ax.to_pixel(0, 0), east = ax.to_pixel(100, 0), north = ax.to_pixel(0, 100);
  EXPECT_NEAR(east.x - o.x, o.y - north.y, 1e-9);
}

// With 12 predictors, at 1280x720 and at 640x360: every text inside the
// frame, none overlapping another, and every predictor in the RMSE list.
TEST(VideoFrames, TextFitsTheFrameWithTwelvePredictors) {
  const auto r = weighed_line_run(); // and the weights of two of them
  for (const cv::Size size : {cv::Size(1280, 720), cv::Size(640, 360)}) {
    render::VideoFrames frames(r, size);
    cv::Mat m;
    render::TextBoxRecorder texts;
    frames.draw(40, m);
    const cv::Rect whole(0, 0, size.width, size.height);
    const auto &boxes = texts.boxes();
    ASSERT_GT(boxes.size(), 20u);
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      EXPECT_EQ(boxes[i].box & whole, boxes[i].box)
          << size << " '" << boxes[i].text << "' at " << boxes[i].box;
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_EQ((boxes[i].box & boxes[j].box).area(), 0)
            << size << " '" << boxes[i].text << "' " << boxes[i].box << " overlaps '"
            << boxes[j].text << "' " << boxes[j].box;
    }
    for (std::size_t p = 0; p < 12; ++p) {
      const std::string name = r.predictors[p].name;
      const bool listed = std::any_of(boxes.begin(), boxes.end(), [&](const auto &b) {
        const auto colon = b.text.find(':');
        const std::string shown = b.text.substr(0, colon);
        return colon != std::string::npos && b.text.find(" m", colon) != std::string::npos &&
               (shown == name ||
                (shown.size() > 2 && shown.compare(shown.size() - 2, 2, "..") == 0 &&
                 name.rfind(shown.substr(0, shown.size() - 2), 0) == 0));
      });
      EXPECT_TRUE(listed) << size << ": " << name << " is not in the RMSE list";
    }
    // At 640x360 the list of 12 takes the whole band.
    EXPECT_EQ(
        std::any_of(boxes.begin(), boxes.end(),
                    [](const auto &b) { return b.text.find(": weights") != std::string::npos; }),
        size.width == 1280)
        << size;
  }
  // Five predictors leave room for the weights at 640x360, and every text fits.
  const auto five = weighed_line_run(5);
  render::VideoFrames frames(five, {640, 360});
  cv::Mat m;
  render::TextBoxRecorder texts;
  frames.draw(40, m);
  ASSERT_FALSE(frames.layout().weights.empty());
  const auto &boxes = texts.boxes();
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    EXPECT_EQ(boxes[i].box & cv::Rect(0, 0, 640, 360), boxes[i].box) << boxes[i].text;
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_EQ((boxes[i].box & boxes[j].box).area(), 0)
          << "'" << boxes[i].text << "' overlaps '" << boxes[j].text << "'";
  }
  EXPECT_TRUE(std::any_of(boxes.begin(), boxes.end(),
                          [](const auto &b) { return b.text.find("50%") != std::string::npos; }));
}

// A component's bar is as long as its weight: 0.25 and 0.75 of its outline
// (to a pixel or two of rounding), in the weights panel only.
TEST(VideoFrames, WeightBarsAreAsLongAsTheWeights) {
  auto r = line_run(2);
  give_components(r, 1, {"first", "second", "none"}, Eigen::RowVector3d(0.25, 0.75, 0));
  render::VideoFrames frames(r, {1280, 720});
  ASSERT_FALSE(frames.layout().weights.empty());
  cv::Mat m;
  frames.draw(30, m);
  const auto longest_run = [&](const cv::Scalar &colour) {
    const cv::Rect &area = frames.layout().weights;
    int longest = 0;
    for (int y = area.y; y < area.y + area.height; ++y) {
      int run = 0;
      for (int x = area.x; x < area.x + area.width; ++x) {
        const auto &px = m.at<cv::Vec3b>(y, x);
        run = px[0] == colour[0] && px[1] == colour[1] && px[2] == colour[2] ? run + 1 : 0;
        longest = std::max(longest, run);
      }
    }
    return longest;
  };
  // Neither label is a predictor's name: palette entries 2 and 3, after the run's two.
  EXPECT_EQ(render::component_colour(r, r.predictors[1], 0), render::predictor_colour(2));
  {
    // A member named as predictor 0 takes its colour only if configured as it is.
    auto named = r;
    auto &owner = named.predictors[1];
    owner.component_labels[1] = named.predictors[0].name;
    EXPECT_EQ(render::component_colour(named, owner, 1), render::predictor_colour(0));
    chaostrack::predictor::Parameters same = named.predictors[0].parameters, other = same;
    same.set("type", named.predictors[0].type);
    other.set("type", named.predictors[0].type);
    other.set("measurement_noise", 123.0);
    owner.parameters.set("members", chaostrack::predictor::ParameterList{same, same, same});
    EXPECT_EQ(render::component_colour(named, owner, 1), render::predictor_colour(0));
    owner.parameters.set("members", chaostrack::predictor::ParameterList{same, other, same});
    EXPECT_EQ(render::component_colour(named, owner, 1), render::predictor_colour(3));
  }
  const int first = longest_run(render::predictor_colour(2)),
            second = longest_run(render::predictor_colour(3));
  // The empty bar's frame, light grey, is as long as a full bar (and one pixel).
  const int outline = longest_run(cv::Scalar(215, 215, 215)) - 1;
  ASSERT_GT(outline, 80);
  EXPECT_NEAR(first, 0.25 * outline, 3.0);
  EXPECT_NEAR(second, 0.75 * outline, 3.0);
  // Without components there is no panel.
  EXPECT_TRUE(render::VideoFrames(line_run(2), {1280, 720}).layout().weights.empty());
}

// Every run plot with 12 predictors: every text inside the image and none
// overlapping another (the y label turned along the axis, the legend beside
// the data, the step-time names on their rows).
TEST(Plot, TextOfEveryRunPlotFitsWithTwelvePredictors) {
  auto r = line_run(12);
  for (std::size_t p = 0; p < r.predictors.size(); ++p) // spread the step times over decades
    r.predictors[p].step_time = {std::pow(10.0, p * 0.4), std::pow(10.0, p * 0.4 + 0.3), 1, 1};
  const auto filters = short_run(80); // horizons 1, 5, 25 and covariances
  const auto weighed = weighed_line_run();
  const std::vector<std::pair<std::string, std::function<cv::Mat()>>> plots = {
      {"horizon_errors", [&] { return render::horizon_error_plot(filters); }},
      {"nees", [&] { return render::nees_plot(filters); }},
      {"trajectory", [&] { return render::trajectory_plot(r); }},
      {"errors", [&] { return render::error_plot(r); }},
      {"block_mae", [&] { return render::block_mae_plot(r); }},
      {"step_time", [&] { return render::step_time_plot(r); }},
      {"weights", [&] { return render::component_weight_plot(weighed); }}};
  for (const auto &[name, draw] : plots) {
    render::TextBoxRecorder texts;
    const cv::Mat m = draw();
    const cv::Rect whole(0, 0, m.cols, m.rows);
    ASSERT_GT(texts.boxes().size(), 5u) << name;
    const auto &boxes = texts.boxes();
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      EXPECT_EQ(boxes[i].box & whole, boxes[i].box) << name << ": '" << boxes[i].text << "'";
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_EQ((boxes[i].box & boxes[j].box).area(), 0)
            << name << ": '" << boxes[i].text << "' " << boxes[i].box << " overlaps '"
            << boxes[j].text << "' " << boxes[j].box;
    }
  }
}

// A predictor 100x worse than the others does not flatten them: the robust
// scale fits the others and names it; the full scale fits it.
TEST(Plot, TheErrorPlotsRobustScaleClipsAnOutlierAndNamesIt) {
  auto r = line_run(3);
  for (int k = 0; k < r.series.truth.rows(); ++k) { // +-1 m, alternating
    const double sign = k % 2 ? 1.0 : -1.0;
    r.predictors[0].next().prediction.row(k) =
        r.series.truth.row(k) + sign * Eigen::RowVector3d(1, 1, 1);
    r.predictors[1].next().prediction.row(k) =
        r.series.truth.row(k) - sign * Eigen::RowVector3d(1, 1, 1);
    r.predictors[2].next().prediction.row(k) =
        r.series.truth.row(k) + Eigen::RowVector3d(100, 100, 100);
  }
  const auto extent = [&](render::ErrorScale scale, std::vector<std::string> *titles) {
    render::TextBoxRecorder texts;
    const cv::Mat m = render::error_plot(r, {1400, 900}, scale);
    for (const auto &b : texts.boxes())
      titles->push_back(b.text);
    cv::Mat data = m(cv::Rect(0, 0, 1000, m.rows)).clone(); // left of the legend
    cv::Mat padded(m.rows, 1230, CV_8UC3, cv::Scalar(255, 255, 255));
    data.copyTo(padded(cv::Rect(0, 0, 1000, m.rows)));
    return extent_of(padded, render::predictor_colour(0), 0, 300) +
           extent_of(padded, render::predictor_colour(1), 0, 300);
  };
  std::vector<std::string> robust_titles, full_titles;
  const int robust = extent(render::ErrorScale::robust, &robust_titles);
  const int full = extent(render::ErrorScale::full, &full_titles);
  EXPECT_GT(robust, 100) << "the +-1 m errors span the panel";
  EXPECT_LT(full, 20) << "the full scale fits the 100 m one";
  EXPECT_TRUE(std::any_of(robust_titles.begin(), robust_titles.end(), [&](const auto &t) {
    return t.find("clipped at the edge: " + r.predictors[2].name) != std::string::npos;
  }));
}

// trajectory.png's top view at equal aspect: the 60-degree turn's circle is
// as wide as it is tall in pixels.
TEST(Plot, TheTopViewOfTheTrajectoryPlotIsRound) {
  const auto sc = scenarios::load_scenario(chaostrack::test::shipped_scenarios() / "turn-60.yaml");
  auto r = scenarios::run_scenario(sc);
  r.predictors.clear(); // the truth alone, none drawn over it
  const cv::Mat m = render::trajectory_plot(r);
  // The straight leg is the lowest black row of the left half; the circle
  // is every black pixel more than 10 rows above it.
  int line = -1;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 80; x < m.cols / 2 - 10; ++x)
      if (m.at<cv::Vec3b>(y, x) == cv::Vec3b(0, 0, 0))
        line = std::max(line, y);
  ASSERT_GT(line, 0);
  int left = m.cols, right = -1, top = m.rows;
  for (int y = 0; y < line - 10; ++y)
    for (int x = 80; x < m.cols / 2 - 10; ++x)
      if (m.at<cv::Vec3b>(y, x) == cv::Vec3b(0, 0, 0)) {
        left = std::min(left, x);
        right = std::max(right, x);
        top = std::min(top, y);
      }
  const double width = right - left, height = line - top;
  ASSERT_GT(width, 50);
  EXPECT_NEAR(width / height, 1.0, 0.04) << width << " x " << height;
}

// The step-time plot: each bar's label reads in ms from 1000 us (its ink is
// that of the expected text drawn alone: "999 us", "1 ms", "2 ms"), the
// median bar is the predictor's colour and the p95 bar that colour x 0.6, as
// the key shows with a grey swatch and the same grey x 0.6.
TEST(Plot, TheStepTimePlotLabelsMillisecondsFromAThousandMicrosecondsAndKeysItsBars) {
  auto r = line_run(3);
  const std::vector<std::pair<double, double>> times = {{999, 3000}, {1000, 5000}, {2000, 9000}};
  for (std::size_t p = 0; p < 3; ++p)
    r.predictors[p].step_time = {times[p].first, times[p].second, times[p].first, times[p].second};
  const cv::Mat m = render::step_time_plot(r);
  const auto same = [](const cv::Vec3b &px, const cv::Scalar &c) {
    for (int i = 0; i < 3; ++i)
      if (px[i] != cv::saturate_cast<uchar>(c[i]))
        return false;
    return true;
  };
  const auto pixels_of = [&](const cv::Scalar &c) {
    std::vector<cv::Point> at;
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x)
        if (same(m.at<cv::Vec3b>(y, x), c))
          at.emplace_back(x, y);
    return at;
  };
  // Columns with dark ink in a box: the first and the last.
  const auto ink = [](const cv::Mat &image, cv::Rect box) {
    box &= cv::Rect(0, 0, image.cols, image.rows);
    int lo = image.cols, hi = -1;
    for (int y = box.y; y < box.y + box.height; ++y)
      for (int x = box.x; x < box.x + box.width; ++x) {
        const auto &px = image.at<cv::Vec3b>(y, x);
        if (px[0] < 150 && px[1] < 150 && px[2] < 150)
          lo = std::min(lo, x), hi = std::max(hi, x);
      }
    return hi - lo + 1;
  };
  const char *labels[] = {"999 us", "1 ms", "2 ms"};
  for (std::size_t p = 0; p < 3; ++p) {
    const auto bar = pixels_of(render::predictor_colour(p));
    ASSERT_FALSE(bar.empty()) << p;
    EXPECT_FALSE(pixels_of(render::predictor_colour(p) * 0.6).empty()) << p;
    int right = 0, bottom = 0;
    for (const auto &q : bar)
      right = std::max(right, q.x), bottom = std::max(bottom, q.y);
    cv::Mat alone(40, 200, CV_8UC3, cv::Scalar(255, 255, 255));
    render::draw_text(alone, labels[p], {10, 25}, 0.38, cv::Scalar(40, 40, 40));
    EXPECT_EQ(ink(m, {right + 1, bottom - 14, 160, 18}), ink(alone, {0, 0, 200, 40})) << labels[p];
    // The name, left of the bars between them, whole: names are cut only
    // beyond a quarter of the width (250 px), and this one is shorter.
    const auto p95 = pixels_of(render::predictor_colour(p) * 0.6);
    int left = m.cols, top = m.rows;
    for (const auto &q : bar)
      left = std::min(left, q.x);
    for (const auto &q : p95)
      top = std::min(top, q.y);
    const std::string &name = r.predictors[p].name;
    ASSERT_LT(render::text_width(name, 0.42), 250) << name;
    cv::Mat whole(40, 400, CV_8UC3, cv::Scalar(255, 255, 255));
    render::draw_text(whole, name, {10, 25}, 0.42, cv::Scalar(40, 40, 40));
    EXPECT_EQ(ink(m, {0, bottom, left - 1, top - bottom}), ink(whole, {0, 0, 400, 40})) << name;
  }
  // The key, above the plot box: two swatches of 15 x 10 pixels.
  const auto has_swatch = [&](const cv::Scalar &c) {
    for (int y = 0; y + 10 <= 40; ++y)
      for (int x = 0; x + 15 <= m.cols; ++x) {
        bool all = true;
        for (int dy = 0; dy < 10 && all; ++dy)
          for (int dx = 0; dx < 15 && all; ++dx)
            all = same(m.at<cv::Vec3b>(y + dy, x + dx), c);
        if (all)
          return true;
      }
    return false;
  };
  EXPECT_TRUE(has_swatch(cv::Scalar(120, 120, 120)));
  EXPECT_TRUE(has_swatch(cv::Scalar(120, 120, 120) * 0.6));
}

// The default mixture (six members) beside an IMM (two modes) at 1280 x 720:
// every weight is shown (in two columns), none cut as "+N more rows", and no
// text overlaps another.
TEST(VideoFrames, EveryWeightOfAMixtureAndAnImmIsShownAt1280x720) {
  auto r = line_run(5);
  give_components(r, 1, {"cv", "ct"}, Eigen::RowVector2d(0.5, 0.5));
  Eigen::RowVectorXd six = Eigen::RowVectorXd::Constant(6, 1.0 / 6);
  give_components(
      r, 4, {"analog", "analog-position", "imm", "otp-ssct-robust", "cv-kalman", "singer"}, six);
  render::VideoFrames frames(r, {1280, 720});
  cv::Mat m;
  render::TextBoxRecorder texts;
  frames.draw(30, m);
  const auto &boxes = texts.boxes();
  EXPECT_FALSE(std::any_of(boxes.begin(), boxes.end(), [](const auto &b) {
    return b.text.find("more rows") != std::string::npos;
  }));
  EXPECT_EQ(
      std::count_if(boxes.begin(), boxes.end(), [](const auto &b) { return b.text == "17%"; }), 6);
  for (std::size_t i = 0; i < boxes.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_EQ((boxes[i].box & boxes[j].box).area(), 0)
          << "'" << boxes[i].text << "' overlaps '" << boxes[j].text << "'";
}
