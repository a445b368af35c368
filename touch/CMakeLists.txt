# touch: LMS200 protocol, transports, emulator (src/lms200/), scan -> touch pipeline and outputs
# (src/pipeline/). Device libraries stay PRIVATE: no termios/libusb/uinput header is public.
# OpenCV core/imgproc (drawing the operator debug view), stb (its PNG) and zlib are PRIVATE too;
# no imgcodecs or videoio, so `fogscreen scan` and `touch` start light.
fog_module(touch)
target_link_libraries(fog_touch
  PUBLIC fog::core
  PRIVATE PkgConfig::LIBUSB PkgConfig::LIBEVDEV util opencv_core opencv_imgproc PkgConfig::STB ZLIB::ZLIB)
