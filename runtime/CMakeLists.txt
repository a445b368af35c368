# runtime: the live exhibit as a library — the site (one reader for the installation and its
# sections), the devices handed in through interfaces, the background scene loader, the frame loop,
# signals and the exhibit API that `fogscreen run`, `demo` and the examples build on.
fog_module(runtime)
target_link_libraries(fog_runtime
  PUBLIC fog::core fog::scenes fog::tracking fog::touch fog::viewer
  PRIVATE fog::reconstruction fog::calibration fmt::fmt)
