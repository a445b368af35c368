# Installs the build tree into a fresh prefix, configures and builds tests/integration/consumer
# against it with find_package(fogscreen), and runs the result on a generated PLY file; then builds
# the example exhibits (examples/) against the same prefix and runs one off-screen.
# Inputs: -DBUILD_DIR= -DSOURCE_DIR= -DWORK_DIR=
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix")
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/integration/consumer" -B "${WORK_DIR}/build" -G Ninja
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
file(WRITE "${WORK_DIR}/two.ply" "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 2 3\n")
run("${WORK_DIR}/build/fog_consumer" "${WORK_DIR}/two.ply")
if(NOT last_output MATCHES "points 2")
  message(FATAL_ERROR "unexpected consumer output:\n${last_output}")
endif()
message(STATUS "consumer output:\n${last_output}")

# The example exhibits, built on their own against the installed package (fog::runtime), and the
# hotspots example run off-screen on the installed default installation.
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/examples" -B "${WORK_DIR}/examples" -G Ninja
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build "${WORK_DIR}/examples")
run("${WORK_DIR}/examples/fog_example_hotspots" --installation
    "${WORK_DIR}/prefix/share/fogscreen/content/default/installation.json" --offscreen "${WORK_DIR}/hotspots"
    --duration 6)
if(NOT EXISTS "${WORK_DIR}/hotspots/frame_005.5s_front-projector.png")
  message(FATAL_ERROR "the installed hotspots example wrote no frames:\n${last_output}")
endif()
message(STATUS "hotspots example (installed):\n${last_output}")
