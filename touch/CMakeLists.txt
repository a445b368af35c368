# touch: LMS200 protocol, transports, emulator (src/lms200/), scan -> touch pipeline and outputs
# (src/pipeline/). Device libraries stay PRIVATE: no termios/libusb/uinput header is public.
# OpenCV (drawing the operator debug view) and zlib are PRIVATE too.
fog_module(touch)
target_link_libraries(fog_touch
  PUBLIC fog::core
  PRIVATE PkgConfig::LIBUSB PkgConfig::LIBEVDEV util opencv_core opencv_imgproc opencv_imgcodecs ZLIB::ZLIB)
