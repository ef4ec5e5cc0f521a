# Malformed-input tests: each NAME.txt here is one case, run as malformed.NAME by
# check_case.cmake, which documents the header keys. In short, a case begins with
#   # expect-exit: 3
#   # expect-error: LINE:COL: error: MESSAGE      (after FILE:, FILE = the path given)
#   # expect-error-file: mesh/NAME.obj           (when the error is in the OBJ file)
# or, for usage and I/O failures without a position,
#   # args: @SCENE@ @NOWHERE@/out.bmp             (the command line, placeholders)
#   # expect-stderr: raycast: error: ...          (the first stderr line starts so)
# OBJ cases keep their meshes in mesh/ and name them `obj_file mesh/NAME.obj`,
# which raycast resolves beside the scene: the cases run from tests/, so the
# scene is given as malformed/NAME.txt and the lookup is really exercised.
# Every case also checks that an existing output survives byte for byte and that
# no temporary file is left beside it.
#
# selftest/ holds checks of the checker: selftest/valid_scene.txt must render
# (a positive control for the scenes the cases break), and each case with a
# `# selftest-fails-with: REGEX` line carries a wrong expectation on purpose; its
# test passes only when check_case.cmake fails with output matching REGEX
# (selftest/clobbering_program.txt runs a stand-in that clobbers the output).
set(check ${CMAKE_CURRENT_SOURCE_DIR}/check_case.cmake)
get_filename_component(run_folder ${CMAKE_CURRENT_SOURCE_DIR} DIRECTORY)  # tests/

file(GLOB cases CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.txt)
list(FILTER cases EXCLUDE REGEX "/CMakeLists\\.txt$")
foreach(case ${cases})
  get_filename_component(name ${case} NAME_WE)
  add_test(NAME malformed.${name}
    COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DCASE=${case} -DCWD=${run_folder}
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/${name} -P ${check})
endforeach()

file(GLOB selftests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/selftest/*.txt)
foreach(case ${selftests})
  get_filename_component(name ${case} NAME_WE)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${case})
  # `# selftest-program: SCRIPT.cmake` runs a misbehaving stand-in instead of raycast.
  set(program $<TARGET_FILE:raycast>)
  file(STRINGS ${case} stand_in REGEX "^# selftest-program: ")
  if(stand_in)
    string(REGEX REPLACE "^# selftest-program: " "" stand_in "${stand_in}")
    set(program "${CMAKE_COMMAND}$<SEMICOLON>-P$<SEMICOLON>${CMAKE_CURRENT_SOURCE_DIR}/selftest/${stand_in}")
  endif()
  add_test(NAME malformed.selftest.${name}
    COMMAND ${CMAKE_COMMAND} -DRAYCAST=${program} -DCASE=${case} -DCWD=${run_folder}
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/selftest.${name} -P ${check})
  file(STRINGS ${case} fails_with REGEX "^# selftest-fails-with: ")
  if(fails_with)
    string(REGEX REPLACE "^# selftest-fails-with: " "" fails_with "${fails_with}")
    set_tests_properties(malformed.selftest.${name} PROPERTIES PASS_REGULAR_EXPRESSION "${fails_with}")
  endif()
endforeach()

# Nesting far beyond the limit (10^5 levels) is refused, not a stack overflow.
foreach(kind group transform)
  add_test(NAME malformed.deep_nesting_${kind}
    COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DKIND=${kind}
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/deep
            -P ${CMAKE_CURRENT_SOURCE_DIR}/deep_nesting.cmake)
endforeach()
