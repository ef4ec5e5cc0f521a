# libFuzzer targets (configure with -DRAYCAST_FUZZ=ON; tests/fuzz/run.sh does
# all of this). They need clang, and the library itself must be instrumented
# too, which the flags of the whole build do:
#   CMAKE_CXX_COMPILER=clang++
#   CMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all"
# The targets add -fsanitize=fuzzer (libFuzzer's main) on top.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RAYCAST_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
  message(WARNING "RAYCAST_FUZZ: CMAKE_CXX_FLAGS lacks -fsanitize=fuzzer-no-link,address,undefined; "
                  "the library will not be instrumented (no coverage feedback, no sanitizers inside it)")
endif()

foreach(target fuzz_scene fuzz_obj fuzz_tile fuzz_png)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE raycast_lib)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
# fuzz_scene copies the project's small meshes into its temporary scene folder.
target_compile_definitions(fuzz_scene PRIVATE RAYCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
