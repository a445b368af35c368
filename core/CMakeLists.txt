fog_module(core)
target_link_libraries(fog_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt Threads::Threads)
target_link_libraries(fog_core PRIVATE ZLIB::ZLIB)
