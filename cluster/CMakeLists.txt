# cluster: several machines in one job (docs/cluster.md). fog::cluster_state, always built: the
# frame state, its codec, the FrameSync interface the runtime drives and the liveness mesh (TCP,
# no MPI). fog::cluster, only with FOG_WITH_MPI: ClusterSync over MPI (start-up handshake,
# per-frame broadcast, swap barrier, scene-load agreement, deadlines).
fog_module(cluster_state SOURCES src/frame_state.cpp src/recording.cpp src/liveness.cpp)
target_link_libraries(fog_cluster_state PUBLIC fog::core)
if(FOG_WITH_MPI)
  fog_module(cluster EXCLUDE src/frame_state.cpp src/recording.cpp src/liveness.cpp)
  target_link_libraries(fog_cluster PUBLIC fog::cluster_state fog::core fog::scenes PRIVATE MPI::MPI_C)
  # The C API only: Open MPI's <mpi.h> would otherwise pull in its deprecated C++ bindings.
  target_compile_definitions(fog_cluster PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
  # The launcher wrapper that maps a lost rank to exit status 75 (docs/cluster.md, "Faults").
  install(PROGRAMS fogscreen-mpirun DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
