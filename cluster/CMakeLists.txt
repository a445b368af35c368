# cluster: the MPI frame-state sync of a cluster job (several machines, one rank per machine or
# several): the frame state and its codec, ClusterSync (start-up handshake, per-frame broadcast,
# swap barrier, scene-load agreement, deadlines). Built only with FOG_WITH_MPI (docs/cluster.md).
fog_module(cluster)
target_link_libraries(fog_cluster PUBLIC fog::core fog::scenes PRIVATE MPI::MPI_C)
# The C API only: Open MPI's <mpi.h> would otherwise pull in its deprecated C++ bindings.
target_compile_definitions(fog_cluster PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
# The launcher wrapper that maps a lost rank to exit status 75 (docs/cluster.md, "Faults").
install(PROGRAMS fogscreen-mpirun DESTINATION ${CMAKE_INSTALL_BINDIR})
