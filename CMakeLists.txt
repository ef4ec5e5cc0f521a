cmake_minimum_required(VERSION 3.20)
project(raycast VERSION 1.0.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(RAYCAST_REAL "double" CACHE STRING "Scalar type of all computations: double or float")
set_property(CACHE RAYCAST_REAL PROPERTY STRINGS double float)

add_library(raycast_lib STATIC
  # core
  src/core/error.cpp
  src/core/file_reader.cpp
  src/core/frustum.cpp
  src/core/image.cpp
  src/core/mat4.cpp
  src/core/memory.cpp
  src/core/suggest.cpp
  src/core/threads.cpp
  # scene
  src/scene/camera.cpp
  src/scene/group.cpp
  src/scene/material.cpp
  src/scene/mesh.cpp
  src/scene/object3d.cpp
  src/scene/plane.cpp
  src/scene/scene.cpp
  src/scene/sphere.cpp
  src/scene/transform.cpp
  src/scene/triangle.cpp
  # io
  src/io/bmp.cpp
  src/io/checksum.cpp
  src/io/deflate.cpp
  src/io/huffman.cpp
  src/io/image_format.cpp
  src/io/inflate.cpp
  src/io/lz77.cpp
  src/io/obj_loader.cpp
  src/io/output_set.cpp
  src/io/parse_number.cpp
  src/io/png.cpp
  src/io/png_filter.cpp
  src/io/ppm.cpp
  src/io/scene_parser.cpp
  src/io/signal_cleanup.cpp
  src/io/tile.cpp
  src/io/tile_merge.cpp
  src/io/tokenizer.cpp
  # accel
  src/accel/bvh.cpp
  src/accel/mesh_bvh.cpp
  src/accel/morton_build.cpp
  src/accel/scene_bvh.cpp
  src/accel/screen_bins.cpp
  # render
  src/render/adaptive_tracer.cpp
  src/render/explain.cpp
  src/render/explain_format.cpp
  src/render/image_diff.cpp
  src/render/renderer.cpp
  src/render/sampler.cpp
)
target_include_directories(raycast_lib PUBLIC include)
# Headers internal to a layer (src/io/lz77.h, ...) are included as "io/lz77.h".
target_include_directories(raycast_lib PRIVATE src)
find_package(Threads REQUIRED)
target_link_libraries(raycast_lib PUBLIC Threads::Threads)
# No fused multiply-add contraction: the bytes of an image must not depend on the compiler's mood.
target_compile_options(raycast_lib PUBLIC -ffp-contract=off)
# Nothing reads errno or the floating-point exception flags: without them,
# loops over a packet's lanes (sqrt, a division beside a select) become vector
# instructions. Neither option changes a single result bit.
target_compile_options(raycast_lib PUBLIC -fno-math-errno -fno-trapping-math)
target_compile_options(raycast_lib PUBLIC -Wall -Wextra)
# The packet traversal is as wide as the target's vectors (ray_packet.h):
# 4 x 4 rays with AVX2 or AVX-512, 2 x 2 with SSE. ON compiles for this
# machine's CPU; OFF gives a binary for any CPU of the architecture (and one
# that valgrind, which lacks AVX-512, can run). The images are the same.
option(RAYCAST_NATIVE "Compile for the building machine's CPU (-march=native)" ON)
if(RAYCAST_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native RAYCAST_HAS_MARCH_NATIVE)
  if(RAYCAST_HAS_MARCH_NATIVE)
    target_compile_options(raycast_lib PUBLIC -march=native)
  endif()
endif()
if(RAYCAST_REAL STREQUAL "float")
  target_compile_definitions(raycast_lib PUBLIC RAYCAST_REAL_FLOAT)
elseif(NOT RAYCAST_REAL STREQUAL "double")
  message(FATAL_ERROR "RAYCAST_REAL must be double or float, not '${RAYCAST_REAL}'")
endif()

# The command line (src/cli): only argument handling, messages and exit codes.
add_executable(raycast
  src/cli/adaptive_options.cpp
  src/cli/diff_command.cpp
  src/cli/explain_command.cpp
  src/cli/legacy_flags.cpp
  src/cli/main.cpp
  src/cli/merge_command.cpp
  src/cli/options.cpp
  src/cli/render_command.cpp
)
target_link_libraries(raycast PRIVATE raycast_lib)
# A course testcase renders in a few milliseconds, and a dynamically linked
# binary spends about a third of its process on loading and relocating the
# C++ runtime (docs/PERFORMANCE.md): the program is linked statically where
# the toolchain can. Sanitizers, and valgrind's interception of malloc, need
# the dynamic runtime, so sanitizer builds default to OFF.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  set(raycast_static_default OFF)
else()
  set(raycast_static_default ON)
endif()
option(RAYCAST_STATIC "Link the raycast program statically (when the toolchain can)" ${raycast_static_default})
if(RAYCAST_STATIC)
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_LINK_OPTIONS -static -pthread)
  check_cxx_source_compiles("#include <thread>
int main() { std::thread t([] {}); t.join(); }" RAYCAST_CAN_LINK_STATIC)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  if(RAYCAST_CAN_LINK_STATIC)
    target_link_options(raycast PRIVATE -static)
  endif()
endif()
target_compile_definitions(raycast PRIVATE RAYCAST_VERSION="${PROJECT_VERSION}")

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

option(RAYCAST_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(RAYCAST_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
