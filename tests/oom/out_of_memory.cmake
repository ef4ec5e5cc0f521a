cmake_minimum_required(VERSION 3.20)
# An allocation failure is a clear error, not an abort: raycast runs under a
# 100 MB address-space limit (ulimit -v) on scenes that need more, and must
# exit 4 with "out of memory" (naming the mesh that did not fit), leaving an existing output untouched and no
# temporary file. A positive control renders a small scene under the same
# limit, so that the limit itself is not what fails.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/out)
set(limit_kb 100000)
set(scene_head "PerspectiveCamera {\n center 0 0 10\n direction 0 0 -1\n up 0 1 0\n angle 30\n")
string(CONCAT scene_tail "}\nLights {\n numLights 1\n DirectionalLight { direction 0 0 -1 color 1 1 1 }\n}\n"
               "Materials {\n numMaterials 1\n Material { diffuseColor 1 0 0 }\n}\n"
               "Group {\n numObjects 1\n MaterialIndex 0\n")
# 2^28 pixels, the largest image allowed: 768 MiB of RGB bytes.
file(WRITE ${WORK}/huge_image.txt "${scene_head} width 16384\n height 16384\n${scene_tail} Sphere { center 0 0 0 radius 1 }\n}\n")
# Four million vertices: 96 MiB of coordinates.
string(REPEAT "v 1 2 3\n" 4000000 vertices)
file(WRITE ${WORK}/huge.obj "${vertices}v 0 0 0\nv 1 0 0\nf 4000001 4000002 1\n")
set(mesh_scene "${scene_head} width 8\n height 8\n${scene_tail} TriangleMesh { obj_file huge.obj }\n}\n")
file(WRITE ${WORK}/huge_mesh.txt "${mesh_scene}")
file(WRITE ${WORK}/small.txt "${scene_head} width 8\n height 8\n${scene_tail} Sphere { center 0 0 0 radius 1 }\n}\n")

function(run_limited scene out status_var errors_var)
  execute_process(COMMAND bash -c "ulimit -v ${limit_kb} && exec \"$0\" --threads 2 \"$1\" \"$2\""
                          ${RAYCAST} ${scene} ${out}
                  RESULT_VARIABLE status ERROR_VARIABLE errors)
  set(${status_var} ${status} PARENT_SCOPE)
  set(${errors_var} "${errors}" PARENT_SCOPE)
endfunction()

run_limited(${WORK}/small.txt ${WORK}/out/small.bmp status errors)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "the positive control failed under the limit (${status}): ${errors}")
endif()

# The message names what ran out: the render's image, the mesh file being parsed.
set(expected_huge_image "raycast: error: out of memory while rendering")
set(expected_huge_mesh "raycast: error: out of memory while parsing '${WORK}/huge.obj'")
foreach(case huge_image huge_mesh)
  set(out ${WORK}/out/${case}.bmp)
  file(WRITE ${out} "existing image\n")
  run_limited(${WORK}/${case}.txt ${out} status errors)
  if(NOT status EQUAL 4)
    message(FATAL_ERROR "${case}: exit ${status}, expected 4 (out of memory): ${errors}")
  endif()
  if(NOT errors STREQUAL "${expected_${case}}\n")
    message(FATAL_ERROR "${case}: stderr was\n${errors}\nexpected '${expected_${case}}'")
  endif()
  file(READ ${out} kept)
  if(NOT kept STREQUAL "existing image\n")
    message(FATAL_ERROR "${case}: the existing output was changed")
  endif()
endforeach()
file(GLOB left ${WORK}/out/*)
list(LENGTH left count)
if(NOT count EQUAL 3)
  message(FATAL_ERROR "files left beside the outputs: ${left}")
endif()

# Too little address space for a second thread's stack: the render goes on
# with fewer threads (the same image), instead of aborting on std::system_error.
file(WRITE ${WORK}/threads.txt "${scene_head} width 64\n height 64\n${scene_tail} Sphere { center 0 0 0 radius 1 }\n}\n")
execute_process(COMMAND ${RAYCAST} --threads 1 ${WORK}/threads.txt ${WORK}/out/threads_reference.bmp RESULT_VARIABLE status)
execute_process(COMMAND bash -c "ulimit -v 10000 && exec \"$0\" --threads 4 \"$1\" \"$2\""
                        ${RAYCAST} ${WORK}/threads.txt ${WORK}/out/threads.bmp
                RESULT_VARIABLE status ERROR_VARIABLE errors)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "threads under a 10 MB address-space limit: exit ${status}: ${errors}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/out/threads.bmp ${WORK}/out/threads_reference.bmp
                RESULT_VARIABLE differs)
if(differs)
  message(FATAL_ERROR "the image rendered with fewer threads differs")
endif()

# An allocation that fails on a helper thread (a tree's build on two
# threads) is the same clear error: from a limit that leaves the build no
# room up to one where the whole run fits, every run exits 0, or 4 with the
# message; none aborts. (A strip of 300,000 triangles, written by awk.)
execute_process(COMMAND awk "BEGIN { n = 150000; for (i = 0; i <= n; i++) printf \"v %d %d 0\\nv %d %d 1\\n\", i, i % 7, i, (i * 3) % 11; for (i = 0; i < n; i++) printf \"f %d %d %d\\nf %d %d %d\\n\", 2 * i + 1, 2 * i + 2, 2 * i + 3, 2 * i + 2, 2 * i + 4, 2 * i + 3 }"
                OUTPUT_FILE ${WORK}/strip.obj RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "awk could not write the strip mesh (${status})")
endif()
file(WRITE ${WORK}/strip.txt "${scene_head} width 20\n height 20\n${scene_tail} TriangleMesh { obj_file strip.obj }\n}\n")
set(completed 0)
set(in_build 0)
foreach(limit RANGE 60000 200000 10000)
  execute_process(COMMAND bash -c "ulimit -v ${limit} && exec \"$0\" --threads 2 --accel bvh \"$1\" \"$2\""
                          ${RAYCAST} ${WORK}/strip.txt ${WORK}/out/strip.bmp
                  RESULT_VARIABLE status ERROR_VARIABLE errors)
  if(status EQUAL 0)
    math(EXPR completed "${completed} + 1")
  elseif(NOT status EQUAL 4 OR NOT errors MATCHES "^raycast: error: out of memory while [^\n]*\n$")
    message(FATAL_ERROR "the strip under ${limit} KB: exit ${status}, expected 0 or 4 (out of memory): ${errors}")
  elseif(errors MATCHES "building the BVH")
    math(EXPR in_build "${in_build} + 1")
  endif()
endforeach()
if(completed EQUAL 0 OR in_build EQUAL 0)
  message(FATAL_ERROR "the strip ran out in the build under ${in_build} limits and rendered under ${completed}: "
                      "the limits no longer reach the build")
endif()
