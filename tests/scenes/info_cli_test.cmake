# Runs `fogscreen info --json` on every real model and checks the counts the data README gives.
if(NOT EXISTS "${DATA}/office1_kinect.pcd")
  message(STATUS "SKIP: ${DATA} is absent (outside clone without ../shared/data)")
  return()
endif()
set(expect
  "office1_kinect.pcd=254456/0"
  "lidar_scan_cloudcompare.ply=69792/0"
  "bunny_zipper_ascii.ply=35947/69451"
  "platonic_shelf_big_endian.ply=50/80"
  "platonic_shelf_ascii.ply=50/80")
foreach(e IN LISTS expect)
  string(REGEX MATCH "^([^=]+)=([0-9]+)/([0-9]+)$" _ "${e}")
  set(file ${CMAKE_MATCH_1})
  set(points ${CMAKE_MATCH_2})
  set(tris ${CMAKE_MATCH_3})
  execute_process(COMMAND ${FOGSCREEN} info --json ${DATA}/${file} OUTPUT_VARIABLE out RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "fogscreen info ${file} failed (${rc}): ${out}")
  endif()
  string(JSON got_points GET "${out}" points)
  string(JSON got_tris GET "${out}" triangles)
  string(JSON bbox_min LENGTH "${out}" bbox_min)
  if(NOT got_points EQUAL points OR NOT got_tris EQUAL tris OR NOT bbox_min EQUAL 3)
    message(FATAL_ERROR "${file}: expected ${points} points / ${tris} triangles, got ${got_points} / ${got_tris}: ${out}")
  endif()
endforeach()
execute_process(COMMAND ${FOGSCREEN} info --json /nonexistent/model.ply OUTPUT_VARIABLE out RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "/nonexistent/model.ply")
  message(FATAL_ERROR "a missing model must fail naming the file: ${rc} ${err}")
endif()

# --scene-entry: a ready entry with the given units and up axis and a fit that suits the film.
execute_process(COMMAND ${FOGSCREEN} info --scene-entry --up-axis z --units m ${DATA}/lidar_scan_cloudcompare.ply
                OUTPUT_VARIABLE out RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fogscreen info --scene-entry failed (${rc}): ${err}")
endif()
string(JSON up GET "${out}" up_axis)
string(JSON units GET "${out}" units)
string(JSON size GET "${out}" fit size_m)
string(JSON anchor GET "${out}" fit anchor)
string(JSON path GET "${out}" path)
if(NOT up STREQUAL "z" OR NOT units STREQUAL "m" OR NOT anchor STREQUAL "centre" OR NOT path MATCHES "lidar_scan"
   OR size LESS_EQUAL 0.5 OR size GREATER 2)
  message(FATAL_ERROR "unexpected scene entry: ${out}")
endif()
execute_process(COMMAND ${FOGSCREEN} info --scene-entry --up-axis w ${DATA}/bunny_zipper_ascii.ply
                OUTPUT_VARIABLE out RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "up_axis: expected one of")
  message(FATAL_ERROR "a bad --up-axis must fail naming the field: ${rc} ${err}")
endif()
