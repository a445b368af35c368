# Head-tracking costs: camera frames (face and marker modes at 640x480) and filter + prediction.
fog_bench(bench_tracking SOURCES tracking_bench.cpp
          LIBS fog::tracking fog::tracking_camera opencv_core opencv_imgproc opencv_imgcodecs opencv_aruco
               opencv_videoio)
target_include_directories(bench_tracking PRIVATE ${CMAKE_SOURCE_DIR}/tests/tracking)
