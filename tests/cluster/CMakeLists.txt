# cluster tests: the frame-state codec and the liveness mesh (unit), and MPI jobs of several ranks on this one machine
# (mpirun --oversubscribe, label cluster): lockstep with a scene switch, a killed rank, a hung
# rank, a late rank, and three ranks rendering the three-film site byte-identical to one process.
fog_test(cluster_frame_state_test SOURCES frame_state_test.cpp LIBS fog::cluster_state fog::scenes LABELS unit TIMEOUT 60)
fog_test(cluster_recording_test SOURCES recording_test.cpp LIBS fog::cluster_state LABELS unit TIMEOUT 60)
fog_test(cluster_liveness_test SOURCES liveness_test.cpp LIBS fog::cluster_state LABELS unit TIMEOUT 60)
fog_fuzzer(fuzz_frame_state SOURCES fuzz_frame_state.cpp LIBS fog::cluster_state
           CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/frame_state)
if(NOT FOG_WITH_MPI)
  return()  # the rest runs MPI jobs
endif()
target_link_libraries(cluster_frame_state_test PRIVATE fog::cluster)
target_compile_definitions(cluster_frame_state_test PRIVATE FOG_TEST_WITH_MPI=1)

add_executable(cluster_ranks cluster_ranks.cpp ${CMAKE_SOURCE_DIR}/tests/viewer/render_fixtures.cpp)
target_include_directories(cluster_ranks PRIVATE ${CMAKE_SOURCE_DIR}/tests/viewer)
target_link_libraries(cluster_ranks PRIVATE fog::cluster fog::viewer fog::scenes MPI::MPI_C)
target_compile_definitions(cluster_ranks PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
fog_project_warnings(cluster_ranks)

# Each test runs tests/cluster/run_ranks.sh: mpirun with --oversubscribe (and --allow-run-as-root
# when root), shared memory only, and the documented exit status checked.
set(_run ${CMAKE_CURRENT_SOURCE_DIR}/run_ranks.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:cluster_ranks>)
foreach(_case lockstep kill hang stop late render)
  add_test(NAME cluster.${_case} COMMAND ${_run} ${_case} ${CMAKE_CURRENT_BINARY_DIR}/${_case})
  set_tests_properties(cluster.${_case} PROPERTIES LABELS "integration;cluster" TIMEOUT 90 RUN_SERIAL TRUE)
endforeach()
# The 60 s run of issue #18 (frames paced at 60 Hz): label soak, not in the default run.
add_test(NAME cluster.soak COMMAND ${_run} soak ${CMAKE_CURRENT_BINARY_DIR}/soak)
set_tests_properties(cluster.soak PROPERTIES LABELS "soak;cluster" TIMEOUT 180 RUN_SERIAL TRUE)

# The same through the app: `fogscreen run --cluster` / `demo --cluster` as MPI jobs, against a
# single-process replay of the recorded frame states (run_fogscreen.sh says what each case holds).
set(_app ${CMAKE_CURRENT_SOURCE_DIR}/run_fogscreen.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:fogscreen>
    ${CMAKE_BINARY_DIR}/content/default)
foreach(_case run-images demo-lockstep run-kill run-stop)
  add_test(NAME cluster.app.${_case} COMMAND ${_app} ${_case} ${CMAKE_CURRENT_BINARY_DIR}/app-${_case})
  set_tests_properties(cluster.app.${_case} PROPERTIES LABELS "integration;cluster" TIMEOUT 300 RUN_SERIAL TRUE)
endforeach()
# 60 s runs (issue #18's lockstep run): the demo on 2 ranks, and the three-film site on 3 ranks
# with every image compared (360). Label soak.
add_test(NAME cluster.app.demo-soak COMMAND ${_app} demo-lockstep ${CMAKE_CURRENT_BINARY_DIR}/app-demo-soak 60)
add_test(NAME cluster.app.run-soak COMMAND ${_app} run-images ${CMAKE_CURRENT_BINARY_DIR}/app-run-soak 60)
set_tests_properties(cluster.app.demo-soak cluster.app.run-soak PROPERTIES LABELS "soak;cluster" TIMEOUT 900
                     RUN_SERIAL TRUE)
