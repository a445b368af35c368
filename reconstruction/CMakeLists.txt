# reconstruction: acquisition data sets -> models. Laser flow (src/laser/), localization (src/localization/),
# data sets (src/acquisition/), graph-cut panoramic stereo (src/stereo/). OpenCV and maxflow stay PRIVATE.
fog_module(reconstruction)
target_link_libraries(fog_reconstruction
  PUBLIC fog::core fog::scenes
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d PkgConfig::MAXFLOW)
