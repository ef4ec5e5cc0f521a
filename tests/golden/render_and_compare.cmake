# Renders SCENE with RENDERER (and the options in the list ARGS) into OUT, then
# `raycast diff`s OUT against GOLDEN.
file(REMOVE ${OUT})
execute_process(COMMAND ${RENDERER} ${ARGS} ${SCENE} ${OUT} RESULT_VARIABLE status ERROR_VARIABLE errors)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${RENDERER} ${SCENE} failed (${status}): ${errors}")
endif()
get_filename_component(diff_image ${OUT} NAME_WE)
get_filename_component(folder ${OUT} DIRECTORY)
execute_process(COMMAND ${RAYCAST} diff ${OUT} ${GOLDEN} --tolerance ${TOLERANCE} --max-fraction ${MAX_FRACTION}
                        --out ${folder}/${diff_image}.diff.bmp
                RESULT_VARIABLE status OUTPUT_VARIABLE report ERROR_VARIABLE errors)
message("${report}${errors}")
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${OUT} differs from ${GOLDEN} (see ${folder}/${diff_image}.diff.bmp)")
endif()
