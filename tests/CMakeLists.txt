# Unit tests: one executable per area, each a list of TEST()s (tests/check.h).
file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
foreach(source ${unit_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE raycast_lib)
  # Unit tests may reach a layer's internal headers (src/io/lz77.h as "io/lz77.h").
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  add_test(NAME unit.${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()

# The independent brute-force renderer that checks the goldens (shares no code).
add_executable(reference_render reference/reference_render.cpp)
target_compile_options(reference_render PRIVATE -Wall -Wextra)

add_subdirectory(golden)
add_subdirectory(input)
add_subdirectory(malformed)

# A render killed by SIGINT or SIGTERM loses nothing.
add_test(NAME signal.interrupt
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/signal/interrupt.sh $<TARGET_FILE:raycast> ${CMAKE_CURRENT_BINARY_DIR}/signal)
# No thread to be had (a process limit): two threads asked for, and a large
# OBJ read on two, go on in one (tests/limits; needs root, else skipped).
add_test(NAME limits.no_threads
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/limits/no_threads.sh $<TARGET_FILE:raycast>)
set_tests_properties(limits.no_threads PROPERTIES SKIP_RETURN_CODE 77)
add_subdirectory(stability)
add_subdirectory(tiles)
add_subdirectory(png)
add_subdirectory(explain)

# Out of memory is a clear error (tests/oom). Sanitizer builds reserve vast
# address ranges of their own, which an address-space limit would break.
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  add_test(NAME oom.address_space_limit
    COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/oom
            -P ${CMAKE_CURRENT_SOURCE_DIR}/oom/out_of_memory.cmake)
  # A mesh file named 10,000 times is loaded once: the scene fits in 200 MB (tests/mesh).
  add_test(NAME mesh.shared_file
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mesh/shared_mesh.sh $<TARGET_FILE:raycast> ${CMAKE_CURRENT_BINARY_DIR}/mesh)
endif()

# --accel lbvh (the Morton-built mesh trees) gives --accel none's bytes on a
# generated mesh that stresses the build (tests/accel); the course testcases
# are compared in tests/golden.
add_test(NAME accel.lbvh_mesh
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/accel/lbvh_same_bytes.sh $<TARGET_FILE:raycast> ${CMAKE_CURRENT_BINARY_DIR}/accel)
# The default's screen bins give --accel none's bytes on the stability scenes
# and generated ones made to stress them (tests/accel).
add_test(NAME accel.screen_bins
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/accel/screen_same_bytes.sh $<TARGET_FILE:raycast>
          ${CMAKE_CURRENT_BINARY_DIR}/accel_screen)
# Which structure --accel auto gives a mesh: the rule README states.
add_test(NAME accel.default_rule
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/accel/default_rule.sh $<TARGET_FILE:raycast>
          ${CMAKE_CURRENT_BINARY_DIR}/accel_rule)

# The progress bar: on a terminal for long renders only (tests/progress).
add_test(NAME progress.terminal_only
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/progress/progress.sh $<TARGET_FILE:raycast> ${CMAKE_CURRENT_BINARY_DIR}/progress)
set_tests_properties(progress.terminal_only PROPERTIES SKIP_RETURN_CODE 77)

# --stats: every key, consistent figures, nothing else changed (tests/stats).
add_test(NAME stats.keys
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stats/stats.sh $<TARGET_FILE:raycast> ${CMAKE_CURRENT_BINARY_DIR}/stats)

# Every path a run writes is checked: aliasing, commit together, special files,
# signals (tests/paths). Cases that need root or a tool are skipped (77).
set(path_cases out_is_scene out_is_scene_dotslash out_is_scene_symlink out_is_scene_hardlink out_is_mesh
    depth_is_scene normals_is_mesh stdout_is_scene merge_out_is_tile diff_out_is_a diff_out_is_b outputs_alias
    aux_name_too_long aux_folder_missing out_folder_is_file file_too_large file_too_large_midway stream_fails_nothing_replaced keeps_permissions
    replaced_holds_only_its_bytes
    out_symlink out_dangling_symlink out_stdout out_stdout_terminal out_stdout_closed out_fifo
    out_fifo_no_reader out_fifo_other_extension out_fifo_other_extension_no_reader aux_stream_takes_format
    out_symlink_other_format merge_stream_format out_char_device out_socket out_immutable stderr_closed_pipe
    signal_INT signal_TERM signal_HUP signal_QUIT signal_XCPU signal_USR1 signal_ALRM signal_RTMIN)
foreach(case ${path_cases})
  add_test(NAME paths.${case}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/paths/paths.sh $<TARGET_FILE:raycast> ${PROJECT_SOURCE_DIR}/testcases ${case})
  set_tests_properties(paths.${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)
endforeach()

# Command-line mistakes get a message that names the fix (tests/cli).
add_test(NAME cli.messages
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/messages.sh $<TARGET_FILE:raycast> ${PROJECT_SOURCE_DIR}/testcases)

# Includes point one way between the layer folders (tests/layers).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layers.include_directions
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME layers.checker
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layers/test_check_layers.py)

# --adaptive (tests/adaptive): threads, tiles and crops give the same bytes;
# thin features are found and converge; flat scenes take the minimum; the
# samples map agrees with --stats; misuse is refused.
foreach(case threads_tiles_crops thin_feature flat samples_map_counts uniform_unchanged explain_agrees refused)
  add_test(NAME adaptive.${case}
    COMMAND ${Python3_EXECUTABLE} -B ${CMAKE_CURRENT_SOURCE_DIR}/adaptive/adaptive_test.py ${case}
            $<TARGET_FILE:raycast> ${CMAKE_CURRENT_BINARY_DIR}/adaptive/${case})
endforeach()

# The benchmark's report (tests/bench/report.py): medians and per-run ratios of a hand-made raw file.
add_test(NAME bench.report COMMAND ${Python3_EXECUTABLE} -B ${CMAKE_CURRENT_SOURCE_DIR}/bench/test_report.py)
# The trade-off's report (tests/bench/tradeoff_report.py): errors of hand-made images.
add_test(NAME bench.tradeoff_report
  COMMAND ${Python3_EXECUTABLE} -B ${CMAKE_CURRENT_SOURCE_DIR}/bench/test_tradeoff_report.py)
