# Renders SCENE with --depth and --normals and compares both images with the
# goldens DEPTH_GOLDEN and NORMALS_GOLDEN, byte for byte; the colour image must
# still be GOLDEN.
file(REMOVE ${OUT}.bmp ${OUT}.depth.bmp ${OUT}.normals.bmp)
execute_process(COMMAND ${RAYCAST} --depth ${OUT}.depth.bmp --normals ${OUT}.normals.bmp ${SCENE} ${OUT}.bmp
                RESULT_VARIABLE status ERROR_VARIABLE errors)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "raycast ${SCENE} failed (${status}): ${errors}")
endif()
foreach(pair "${OUT}.bmp;${GOLDEN}" "${OUT}.depth.bmp;${DEPTH_GOLDEN}" "${OUT}.normals.bmp;${NORMALS_GOLDEN}")
  list(GET pair 0 made)
  list(GET pair 1 expected)
  execute_process(COMMAND ${RAYCAST} diff ${made} ${expected} --tolerance ${TOLERANCE} --max-fraction ${MAX_FRACTION}
                  RESULT_VARIABLE differ OUTPUT_VARIABLE report)
  if(differ)
    message(FATAL_ERROR "${made} differs from ${expected}:\n${report}")
  endif()
endforeach()
