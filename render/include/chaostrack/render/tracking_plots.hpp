#pragma once
// The render room: a tracker's run drawn. gospa.png: GOSPA per scan of
// every tracker, and its parts (localisation, missed, false) for each;
// tracks.png: a top view per tracker of the truths (black), every detection
// (the targets' dark grey, false alarms light grey: the origin is shown to
// the viewer only), and the tracks, each in its identity's colour,
// confirmed as lines and tentative as dots.
#include "chaostrack/scenarios/run/tracking_run.hpp"

#include <opencv2/core.hpp>

#include <filesystem>
#include <vector>

namespace chaostrack::render {

cv::Mat gospa_plot(const scenarios::TrackingResult &result, cv::Size size = {1400, 900});
cv::Mat tracks_plot(const scenarios::TrackingResult &result, cv::Size panel = {900, 700});
std::vector<std::filesystem::path> write_tracking_plots(const scenarios::TrackingResult &result,
                                                        const std::filesystem::path &directory);

} // namespace chaostrack::render
