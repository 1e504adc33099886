# H.264 decoding of the AR.Drone's PaVE frames with FFmpeg's libavcodec (Debian libavcodec-dev,
# libswscale-dev), kept out of the pure protocol target.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavcodec libavutil libswscale)

skytrack_add_module(NAME ardrone_video
  SOURCES src/h264.cpp
  PUBLIC_DEPS skytrack::ardrone skytrack::core opencv_core
  PRIVATE_DEPS PkgConfig::LIBAV
)

skytrack_add_test(NAME ardrone_video_test
  SOURCES test/h264_test.cpp
  DEPS skytrack::ardrone_video opencv_videoio opencv_imgproc)
