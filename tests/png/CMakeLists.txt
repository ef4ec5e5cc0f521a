# PNG and PPM against an implementation we did not write (Python's zlib and
# tests/png/pngutil.py), and hostile files for `raycast diff`. Skipped (77)
# without python3.
file(GLOB course_scenes CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/testcases/*.txt)
foreach(scene ${course_scenes})
  get_filename_component(name ${scene} NAME_WE)
  add_test(NAME png.independence.${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${CMAKE_CURRENT_SOURCE_DIR}/independence.py
            $<TARGET_FILE:raycast> ${scene} ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(png.independence.${name} PROPERTIES SKIP_RETURN_CODE 77)
endforeach()

# Sanitizer builds reserve vast address ranges of their own, which the
# script's address-space limit would break.
set(memory_limit "")
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  set(memory_limit --no-memory-limit)
endif()
add_test(NAME png.hostile
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${CMAKE_CURRENT_SOURCE_DIR}/hostile.py
          $<TARGET_FILE:raycast> ${CMAKE_CURRENT_BINARY_DIR} ${memory_limit})
set_tests_properties(png.hostile PROPERTIES SKIP_RETURN_CODE 77)

# README's gallery (tests/golden/make_gallery.sh) holds the goldens' pixels.
foreach(scene ${course_scenes})
  get_filename_component(name ${scene} NAME_WE)
  add_test(NAME png.gallery.${name}
    COMMAND $<TARGET_FILE:raycast> diff ${PROJECT_SOURCE_DIR}/tests/golden/png/${name}.png
            ${PROJECT_SOURCE_DIR}/tests/golden/${name}.bmp)
endforeach()

# OUT, --depth, --normals, merge's OUT and diff --out each follow their extension.
add_test(NAME png.every_output
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/every_output.sh $<TARGET_FILE:raycast>
          ${PROJECT_SOURCE_DIR}/testcases/scene03_sphere.txt ${CMAKE_CURRENT_BINARY_DIR})
