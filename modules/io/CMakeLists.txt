skytrack_add_module(NAME io
  SOURCES src/frame_source.cpp src/video_writer.cpp src/script.cpp src/atomic_file.cpp
  PUBLIC_DEPS skytrack::core opencv_core
  PRIVATE_DEPS opencv_imgcodecs opencv_imgproc opencv_videoio
)

skytrack_add_test(NAME io_test
  SOURCES test/frame_source_test.cpp test/video_writer_test.cpp test/atomic_file_test.cpp
  DEPS skytrack::io opencv_imgcodecs opencv_imgproc opencv_videoio)
