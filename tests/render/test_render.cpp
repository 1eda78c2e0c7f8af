// Off-screen plots and videos: tick choice, pixel placement, read-back.
#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/run_render.hpp"
#include "chaostrack/render/sweep_plots.hpp"
#include "chaostrack/scenarios/runner.hpp"
#include "chaostrack/scenarios/scenario.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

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
      scenarios::load_scenario(fs::path(CHAOSTRACK_SHIPPED_SCENARIOS) / "turn-30-noisy.yaml");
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
  auto sc = scenarios::load_scenario(fs::path(CHAOSTRACK_SHIPPED_SCENARIOS) / "turn-30-noisy.yaml");
  sc.metrics.horizons = {5, 25};
  scenarios::RunOptions o;
  o.max_samples = 80;
  const auto r = scenarios::run_scenario(sc, o);
  const auto dir = temp_dir("plots");
  const auto files = render::write_run_plots(r, dir);
  ASSERT_EQ(files.size(), 6u);
  EXPECT_EQ(files[4].filename(), "horizon_errors.png");
  EXPECT_EQ(files[5].filename(), "nees.png");
  const int n = static_cast<int>(r.predictors.size());
  ASSERT_EQ(r.predictors[0].type, "persistence"); // no covariance: not in nees.png
  for (const auto &f : files) {
    SCOPED_TRACE(f.string());
    const cv::Mat m = cv::imread(f.string());
    ASSERT_FALSE(m.empty());
    EXPECT_GT(m.cols, 500);
    // Drawn, not only named in the legend: a blank plot or a missing series fails.
    const bool nees = f.filename() == "nees.png";
    for (int p = nees ? 1 : 0; p < n; ++p)
      EXPECT_GT(pixels_of(m, render::predictor_colour(p), n), 40) << r.predictors[p].name;
    if (nees) {
      EXPECT_EQ(pixels_of(m, render::predictor_colour(0), n), 0);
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
  auto sc = scenarios::load_scenario(fs::path(CHAOSTRACK_SHIPPED_SCENARIOS) / "turn-30.yaml");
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
  while (in.read(frame)) {
    EXPECT_EQ(frame.cols, 640);
    EXPECT_EQ(frame.rows, 360);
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
  r.predictors[0].next().covariance *= 100; // sd 10 x larger
  const auto last_frame = [&](const scenarios::RunResult &run, const std::string &name) {
    const auto dir = temp_dir(name);
    render::VideoOptions o;
    o.width = 640;
    o.height = 360;
    render::write_run_video(run, dir / "v.mp4", o);
    cv::VideoCapture in((dir / "v.mp4").string(), cv::CAP_FFMPEG);
    cv::Mat frame, before_last, last; // the last frame has no next point to predict
    while (in.read(frame)) {
      before_last = last;
      last = frame.clone();
    }
    return before_last;
  };
  const cv::Mat with = last_frame(r, "ellipse");
  r.predictors[0].next().covariance_valid.assign(r.series.size(), false);
  const cv::Mat without = last_frame(r, "no-ellipse");
  const int a = pixels_of(with, render::predictor_colour(0)),
            b = pixels_of(without, render::predictor_colour(0));
  EXPECT_GT(a, b + 100) << a << " vs " << b;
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
