# tracking: head pose sources (camera face/marker, opentrack UDP, VRPN TCP, simulated path, replay),
# filtering and prediction, the tracker->S transform. OpenCV and socket code stay PRIVATE.
fog_module(tracking)
target_link_libraries(fog_tracking
  PUBLIC fog::core
  PRIVATE opencv_core opencv_imgproc opencv_objdetect opencv_calib3d opencv_videoio opencv_aruco
          opencv_imgcodecs Threads::Threads)
