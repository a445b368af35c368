# fogscreen-calibrate: one *_command.cpp per procedure (touch, tracker, projector, camera) over
# fog::calibration; its screens are OpenCV-drawn images shown through the viewer's window layer.
file(GLOB _fog_calibrate_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
fog_app(fogscreen-calibrate SOURCES ${_fog_calibrate_sources}
        LIBS fog::calibration fog::runtime fog::viewer CLI11::CLI11 opencv_core opencv_imgproc opencv_imgcodecs
             opencv_videoio)
