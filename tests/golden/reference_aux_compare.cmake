# Renders SCENE with the independent reference renderer REFERENCE using
# --depth (followed by the NEAR;FAR pair in the list RANGE, if given) and
# --normals, then `raycast diff`s both images (TOLERANCE, MAX_FRACTION) with
#   DEPTH_GOLDEN and NORMALS_GOLDEN, when given; otherwise with
#   RAYCAST's own depth and normal images of SCENE, rendered with the same
#   --depth/--normals arguments.
file(REMOVE ${OUT}.bmp ${OUT}.depth.bmp ${OUT}.normals.bmp)
execute_process(COMMAND ${REFERENCE} --depth ${OUT}.depth.bmp ${RANGE} --normals ${OUT}.normals.bmp
                        ${SCENE} ${OUT}.bmp
                RESULT_VARIABLE status ERROR_VARIABLE errors)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${REFERENCE} ${SCENE} failed (${status}): ${errors}")
endif()
set(made ${OUT}.depth.bmp ${OUT}.normals.bmp)
if(DEFINED DEPTH_GOLDEN AND DEFINED NORMALS_GOLDEN)
  set(expected ${DEPTH_GOLDEN} ${NORMALS_GOLDEN})
else()
  set(expected ${OUT}.raycast.depth.bmp ${OUT}.raycast.normals.bmp)
  file(REMOVE ${OUT}.raycast.bmp ${expected})
  execute_process(COMMAND ${RAYCAST} --quiet --depth ${OUT}.raycast.depth.bmp ${RANGE}
                          --normals ${OUT}.raycast.normals.bmp ${SCENE} ${OUT}.raycast.bmp
                  RESULT_VARIABLE status ERROR_VARIABLE errors)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "${RAYCAST} ${SCENE} failed (${status}): ${errors}")
  endif()
endif()
set(failures "")
foreach(a b IN ZIP_LISTS made expected)
  get_filename_component(diff_image ${a} NAME_WLE)
  get_filename_component(folder ${a} DIRECTORY)
  execute_process(COMMAND ${RAYCAST} diff ${a} ${b} --tolerance ${TOLERANCE} --max-fraction ${MAX_FRACTION}
                          --out ${folder}/${diff_image}.diff.bmp
                  RESULT_VARIABLE differ OUTPUT_VARIABLE report ERROR_VARIABLE errors)
  message("${a} vs ${b}:\n${report}${errors}")
  if(NOT differ EQUAL 0)
    string(APPEND failures "${a} differs from ${b} (see ${folder}/${diff_image}.diff.bmp)\n")
  endif()
endforeach()
if(failures)
  message(FATAL_ERROR "${failures}")
endif()
