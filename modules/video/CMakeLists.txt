# Video over RTP/H.264 (issue 13): the sender encodes with libavcodec (libx264) and muxes RTP with
# libavformat; the receiver decodes with OpenCV's GStreamer backend on a reader thread. Depends on io
# (the receiver is an io::FrameSource); io does not know about it (video::open_source defers to io).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil)
find_package(Threads REQUIRED)

skytrack_add_module(NAME video
  SOURCES src/url.cpp src/rtp_sender.cpp src/rtp_receiver.cpp src/gstreamer_check.cpp src/glib_log_filter.cpp src/frame_code.cpp
          src/open_source.cpp
  PUBLIC_DEPS skytrack::io skytrack::core opencv_core
  PRIVATE_DEPS PkgConfig::LIBAV opencv_imgproc opencv_videoio Threads::Threads ${CMAKE_DL_LIBS}
)

skytrack_add_test(NAME video_test
  SOURCES test/url_test.cpp test/frame_code_test.cpp test/rtp_test.cpp
  DEPS skytrack::video opencv_imgproc opencv_videoio)

# Latency of the video link on loopback (sender call -> decoded frame on the reader thread), not a
# Google Benchmark: it reports the distribution (median, p99) of matched frames as JSON.
if(SKYTRACK_BUILD_BENCHMARKS)
  add_executable(video_latency_bench bench/video_latency_bench.cpp)
  target_link_libraries(video_latency_bench PRIVATE skytrack::video opencv_imgproc nlohmann_json::nlohmann_json)
  skytrack_target_defaults(video_latency_bench)
endif()
