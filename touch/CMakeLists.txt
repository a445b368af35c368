# touch: LMS200 protocol, transports, emulator (src/lms200/), scan -> touch pipeline and outputs
# (src/pipeline/). Device libraries stay PRIVATE: no termios/libusb/uinput header is public.
fog_module(touch)
target_link_libraries(fog_touch
  PUBLIC fog::core
  PRIVATE PkgConfig::LIBUSB PkgConfig::LIBEVDEV util ${FOG_TOUCH_EXTRA_PRIVATE_LIBS})
