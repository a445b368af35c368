# runtime: the live exhibit as a library — the site (one reader for the installation and its
# sections), the devices handed in through interfaces, the background scene loader, the frame loop,
# signals and the exhibit API that `fogscreen run`, `demo` and the examples build on.
# Two libraries: fog::site (site.hpp: the installation and its sections, no GL, OpenCV or
# reconstruction, for the light `touch` and `track` commands) and fog::runtime (the rest).
fog_module(runtime EXCLUDE src/site.cpp)
fog_module(site SOURCES src/site.cpp)
target_link_libraries(fog_site PUBLIC fog::core fog::scenes fog::tracking fog::touch)
target_link_libraries(fog_runtime
  PUBLIC fog::core fog::site fog::scenes fog::tracking fog::touch fog::viewer fog::cluster_state
  PRIVATE fog::reconstruction fog::calibration fmt::fmt)
# Live sites may track with a camera: the library fog::tracking opens for it is built with this one.
add_dependencies(fog_runtime fog_tracking_camera)
