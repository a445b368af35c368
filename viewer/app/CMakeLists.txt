# The fogscreen app: one cmd_<name>.cpp per sub-command, each registering itself (command.hpp).
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
set(app_libs CLI11::CLI11)
foreach(module IN LISTS FOG_MODULES)
  if(TARGET fog_${module})
    list(APPEND app_libs fog::${module})
  endif()
endforeach()
fog_app(fogscreen SOURCES main.cpp ${command_sources} LIBS ${app_libs} ${FOG_APP_EXTRA_LIBS})
# Where the bundled default installation is generated (see scenes/CMakeLists.txt).
target_compile_definitions(fogscreen PRIVATE
  FOG_BUILD_CONTENT_DIR="${CMAKE_BINARY_DIR}/content"
  FOG_INSTALL_CONTENT_DIR="${CMAKE_INSTALL_FULL_DATADIR}/fogscreen/content")
# `render` builds the models of scenes that name acquisition data sets when the library exists.
if(TARGET fog_reconstruction)
  target_compile_definitions(fogscreen PRIVATE FOG_HAVE_RECONSTRUCTION=1)
endif()
