# A stand-in for raycast that misbehaves the ways check_case.cmake guards against:
# run as `cmake -P clobbering_program.cmake SCENE OUT`, it overwrites OUT, leaves
# a temporary beside it and fails. Used by selftest/clobbering_program.txt.
get_filename_component(folder "${CMAKE_ARGV4}" DIRECTORY)
get_filename_component(name "${CMAKE_ARGV4}" NAME)
file(WRITE "${CMAKE_ARGV4}" "clobbered")
file(WRITE "${folder}/.${name}.tmp-42" "half-written")
message(FATAL_ERROR "bad scene")
