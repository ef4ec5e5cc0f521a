# Unit tests: one executable per area, each a list of TEST()s (tests/check.h).
file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
foreach(source ${unit_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE raycast_lib)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME unit.${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()

# The independent brute-force renderer that checks the goldens (shares no code).
add_executable(reference_render reference/reference_render.cpp)
target_compile_options(reference_render PRIVATE -Wall -Wextra)

add_subdirectory(golden)
add_subdirectory(malformed)

# A render killed by SIGINT or SIGTERM loses nothing.
add_test(NAME signal.interrupt
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/signal/interrupt.sh $<TARGET_FILE:raycast> ${CMAKE_CURRENT_BINARY_DIR}/signal)
add_subdirectory(stability)
add_subdirectory(tiles)
add_subdirectory(png)

# Out of memory is a clear error (tests/oom). Sanitizer builds reserve vast
# address ranges of their own, which an address-space limit would break.
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  add_test(NAME oom.address_space_limit
    COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/oom
            -P ${CMAKE_CURRENT_SOURCE_DIR}/oom/out_of_memory.cmake)
endif()

# The progress bar: on a terminal for long renders only (tests/progress).
add_test(NAME progress.terminal_only
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/progress/progress.sh $<TARGET_FILE:raycast> ${CMAKE_CURRENT_BINARY_DIR}/progress)
set_tests_properties(progress.terminal_only PROPERTIES SKIP_RETURN_CODE 77)

# --stats: every key, consistent figures, nothing else changed (tests/stats).
add_test(NAME stats.keys
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stats/stats.sh $<TARGET_FILE:raycast> ${CMAKE_CURRENT_BINARY_DIR}/stats)
