#pragma once
// The render room: a tracker's run drawn and filmed. gospa.png: GOSPA per scan of
// every tracker, and its parts (localisation, missed, false) for each;
// tracks.png: a top view per tracker of the truths (black), every detection
// (the targets' dark grey, false alarms light grey: the origin is shown to
// the viewer only), and the tracks, each in its identity's colour,
// confirmed as lines and tentative as dots.
#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/run_render.hpp"
#include "chaostrack/scenarios/run/tracking_run.hpp"

#include <opencv2/core.hpp>

#include <filesystem>
#include <utility>
#include <vector>

namespace chaostrack::render {

// The top views' x and y ranges: the truths' (else the detections'), padded by 15 %.
std::pair<Range, Range> top_view_ranges(const scenarios::TrackingResult &result);
cv::Mat gospa_plot(const scenarios::TrackingResult &result, cv::Size size = {1400, 900});
cv::Mat tracks_plot(const scenarios::TrackingResult &result, cv::Size panel = {900, 700});
// video.mp4: a frame a scan (at most 10 frames/s), a top view per tracker
// (the first 4): the truths' trails, each target now (circled red where no
// confirmed track holds it), the scan's detections (false alarms lighter),
// each track's gate for the scan (the x-y shadow of S = P + R at the gate's
// chi-square threshold; grey while tentative), confirmed tracks with their
// trail and identity in its colour, tentative ones as grey rings. Throws std::runtime_error
// naming what failed (no half-written file is left).
// Frame `scan` of that video (throws std::invalid_argument past the last).
cv::Mat tracking_frame(const scenarios::TrackingResult &result, std::size_t scan,
                       cv::Size size = {1280, 720});
VideoReport write_tracking_video(const scenarios::TrackingResult &result,
                                 const std::filesystem::path &path,
                                 const VideoOptions &options = {});
std::vector<std::filesystem::path> write_tracking_plots(const scenarios::TrackingResult &result,
                                                        const std::filesystem::path &directory);

} // namespace chaostrack::render
