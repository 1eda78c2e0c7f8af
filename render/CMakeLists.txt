chaostrack_add_library(
  render
  SOURCES src/plot.cpp src/run_plots.cpp src/run_video.cpp src/video_encoder.cpp src/video_frames.cpp src/sweep_plots.cpp src/horizon_plots.cpp src/weight_plots.cpp src/experiment_plots.cpp src/tune_plots.cpp src/tracking_plots.cpp src/tracking_video.cpp
  PUBLIC_DEPS chaostrack::run chaostrack::sweeps chaostrack::experiments opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs FFmpeg::FFmpeg fmt::fmt TBB::tbb)
add_subdirectory(report) # chaostrack::report
