# Golden images: one per scene in testcases/. Each was checked against the
# independent reference renderer (tests/reference) and looked at before it was
# committed; these tests keep both facts true:
#   golden.NAME     raycast's render equals the golden, byte for byte;
#   reference.NAME  the reference renderer's render equals the golden too. It
#                   shares no code with raycast, so the two may round apart on
#                   a silhouette pixel: at most 0.1% of pixels may differ.
#   bruteforce.NAME `--accel none` (every primitive, one thread) gives the
#                   golden's bytes: the BVH changes nothing;
#   threads.NAME    1, 2 and 7 threads give the golden's bytes.
#
# The goldens are double-precision images. A float build (RAYCAST_REAL=float)
# must match them within 1 level, with at most 0.1% of pixels beyond: float's
# 24-bit significand leaves a relative error near 1e-6 in a colour, which moves
# int(c * 255) to the next level only where c * 255 lies within ~3e-4 of an
# integer (a few pixels in ten thousand); a hit or a miss can change only on a
# silhouette. Measured: at most 1 level, on at most 0.006% of the channels.
if(RAYCAST_REAL STREQUAL "float")
  set(golden_tolerance 1)
  set(golden_fraction 0.001)
else()
  set(golden_tolerance 0)
  set(golden_fraction 0)
endif()
file(GLOB scenes CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/testcases/*.txt)
foreach(scene ${scenes})
  get_filename_component(name ${scene} NAME_WE)
  set(golden ${CMAKE_CURRENT_SOURCE_DIR}/${name}.bmp)
  add_test(NAME golden.${name}
    COMMAND ${CMAKE_COMMAND} -DRENDERER=$<TARGET_FILE:raycast> -DRAYCAST=$<TARGET_FILE:raycast>
            -DSCENE=${scene} -DGOLDEN=${golden} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${name}.bmp
            -DTOLERANCE=${golden_tolerance} -DMAX_FRACTION=${golden_fraction}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/render_and_compare.cmake)
  add_test(NAME bruteforce.${name}
    COMMAND ${CMAKE_COMMAND} -DRENDERER=$<TARGET_FILE:raycast> -DRAYCAST=$<TARGET_FILE:raycast>
            "-DARGS=--accel;none;--threads;1"
            -DSCENE=${scene} -DGOLDEN=${golden} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${name}.none.bmp
            -DTOLERANCE=${golden_tolerance} -DMAX_FRACTION=${golden_fraction}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/render_and_compare.cmake)
  foreach(threads 1 2 7)
    add_test(NAME threads.${name}.${threads}
      COMMAND ${CMAKE_COMMAND} -DRENDERER=$<TARGET_FILE:raycast> -DRAYCAST=$<TARGET_FILE:raycast>
              "-DARGS=--threads;${threads}"
              -DSCENE=${scene} -DGOLDEN=${golden} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${name}.t${threads}.bmp
              -DTOLERANCE=${golden_tolerance} -DMAX_FRACTION=${golden_fraction}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/render_and_compare.cmake)
  endforeach()
  add_test(NAME reference.${name}
    COMMAND ${CMAKE_COMMAND} -DRENDERER=$<TARGET_FILE:reference_render> -DRAYCAST=$<TARGET_FILE:raycast>
            -DSCENE=${scene} -DGOLDEN=${golden} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${name}.reference.bmp
            -DTOLERANCE=0 -DMAX_FRACTION=0.001
            -P ${CMAKE_CURRENT_SOURCE_DIR}/render_and_compare.cmake)
endforeach()

# Several samples per pixel: --spp 1 is the default image, and the jittered
# samples depend on the seed only, never on the thread count.
foreach(name scene01_basic scene06_bunny_1k scene09_transforms)
  set(scene ${PROJECT_SOURCE_DIR}/testcases/${name}.txt)
  add_test(NAME spp.${name}.1
    COMMAND ${CMAKE_COMMAND} -DRENDERER=$<TARGET_FILE:raycast> -DRAYCAST=$<TARGET_FILE:raycast>
            "-DARGS=--spp;1" -DSCENE=${scene} -DGOLDEN=${CMAKE_CURRENT_SOURCE_DIR}/${name}.bmp
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${name}.spp1.bmp -DTOLERANCE=${golden_tolerance} -DMAX_FRACTION=${golden_fraction}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/render_and_compare.cmake)
  # Packets of jittered rays through the BVHs against every primitive, ray by ray.
  add_test(NAME spp.${name}.5.bruteforce
    COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DSCENE=${scene}
            "-DARGS_A=--spp;5;--seed;3" "-DARGS_B=--spp;5;--seed;3;--accel;none;--threads;1"
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${name}.spp5.none
            -P ${CMAKE_CURRENT_SOURCE_DIR}/same_bytes.cmake)
  foreach(spp 4 5)
    add_test(NAME spp.${name}.${spp}.threads
      COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DSCENE=${scene}
              "-DARGS_A=--spp;${spp};--seed;3;--threads;1" "-DARGS_B=--spp;${spp};--seed;3;--threads;7"
              -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${name}.spp${spp}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/same_bytes.cmake)
  endforeach()
endforeach()

# --accel lbvh (mesh trees by the Morton build) gives --accel none's bytes.
foreach(name scene01_basic scene05_bunny_200 scene06_bunny_1k scene09_transforms scene10_obj_forms)
  add_test(NAME lbvh.${name}
    COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DSCENE=${PROJECT_SOURCE_DIR}/testcases/${name}.txt
            "-DARGS_A=--accel;lbvh;--threads;2" "-DARGS_B=--accel;none;--threads;1"
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${name}.lbvh
            -P ${CMAKE_CURRENT_SOURCE_DIR}/same_bytes.cmake)
endforeach()

# --size W H renders exactly what the scene would with that width and height.
add_test(NAME size.scene01_basic.100x60
  COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DSCENE=${PROJECT_SOURCE_DIR}/testcases/scene01_basic.txt
          -DSCENE_B=${CMAKE_CURRENT_SOURCE_DIR}/size/scene01_basic_100x60.txt
          "-DARGS_A=--size;100;60" "-DARGS_B=--threads;1"
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/scene01_basic.size
          -P ${CMAKE_CURRENT_SOURCE_DIR}/same_bytes.cmake)

# Depth and normal images (--depth, --normals) of the course testcases, from
# the same rays as the colour image.
foreach(scene ${scenes})
  get_filename_component(name ${scene} NAME_WE)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/depth/${name}.bmp)
    add_test(NAME aux.${name}
      COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DSCENE=${scene}
              -DGOLDEN=${CMAKE_CURRENT_SOURCE_DIR}/${name}.bmp
              -DDEPTH_GOLDEN=${CMAKE_CURRENT_SOURCE_DIR}/depth/${name}.bmp
              -DNORMALS_GOLDEN=${CMAKE_CURRENT_SOURCE_DIR}/normals/${name}.bmp
              -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${name}.aux
              -DTOLERANCE=${golden_tolerance} -DMAX_FRACTION=${golden_fraction}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/aux_compare.cmake)
  endif()
endforeach()

# The same depth and normal goldens, made again by the independent reference
# renderer (tests/reference: brute force, its own intersection formulas) with
# --depth (NEAR/FAR from the range of the hits on bounded objects) and --normals.
#   reference_aux.NAME   the reference's images equal depth/NAME.bmp and
#                        normals/NAME.bmp.
# Two renderers with different intersection formulas may round apart where
# t or a normal component lands within ~1e-15 of a quantization level, or
# hit/miss on a silhouette pixel; as for reference.NAME, at most 0.1% of the
# pixels may differ, by any amount (TOLERANCE 0, so an off-by-one offset over a
# region still counts). Measured (double build, 200x200 each): both images of
# scene01..07 are byte-identical to the goldens: max difference 0, 0 pixels
# over tolerance, for depth and for normals on every scene.
foreach(scene ${scenes})
  get_filename_component(name ${scene} NAME_WE)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/depth/${name}.bmp)
    add_test(NAME reference_aux.${name}
      COMMAND ${CMAKE_COMMAND} -DREFERENCE=$<TARGET_FILE:reference_render> -DRAYCAST=$<TARGET_FILE:raycast>
              -DSCENE=${scene}
              -DDEPTH_GOLDEN=${CMAKE_CURRENT_SOURCE_DIR}/depth/${name}.bmp
              -DNORMALS_GOLDEN=${CMAKE_CURRENT_SOURCE_DIR}/normals/${name}.bmp
              -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${name}.reference_aux
              -DTOLERANCE=0 -DMAX_FRACTION=0.001
              -P ${CMAKE_CURRENT_SOURCE_DIR}/reference_aux_compare.cmake)
  endif()
endforeach()
# An explicit range, --depth FILE 9 13, on scene01: its hits run from t ~ 8.2
# (front of the nearest spheres) out along the floor plane, so the range clips
# at both ends (22% of the pixels clamp to white, the far floor to black). The
# reference's depth and normal images are compared with raycast run the same
# way. Measured (double build): byte-identical, max difference 0. A float build
# of raycast gets its own 1-level allowance, as for the goldens above.
add_test(NAME reference_aux.scene01_basic.range
  COMMAND ${CMAKE_COMMAND} -DREFERENCE=$<TARGET_FILE:reference_render> -DRAYCAST=$<TARGET_FILE:raycast>
          -DSCENE=${PROJECT_SOURCE_DIR}/testcases/scene01_basic.txt "-DRANGE=9;13"
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/scene01_basic.reference_aux_range
          -DTOLERANCE=${golden_tolerance} -DMAX_FRACTION=0.001
          -P ${CMAKE_CURRENT_SOURCE_DIR}/reference_aux_compare.cmake)
# NEAR == FAR (--depth FILE 9 9): white up to t = 9, black beyond it; and a
# range whose width exceeds the largest Real (its halves are taken): every
# hit a mid grey. Each against the reference run the same way.
if(RAYCAST_REAL STREQUAL "float")
  set(widest_range "-3e38;3e38")
else()
  set(widest_range "-1e308;1e308")
endif()
foreach(case IN ITEMS "point;9;9" "widest;${widest_range}")
  list(POP_FRONT case label)
  add_test(NAME reference_aux.scene01_basic.range_${label}
    COMMAND ${CMAKE_COMMAND} -DREFERENCE=$<TARGET_FILE:reference_render> -DRAYCAST=$<TARGET_FILE:raycast>
            -DSCENE=${PROJECT_SOURCE_DIR}/testcases/scene01_basic.txt "-DRANGE=${case}"
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/scene01_basic.reference_aux_range_${label}
            -DTOLERANCE=${golden_tolerance} -DMAX_FRACTION=0.001
            -P ${CMAKE_CURRENT_SOURCE_DIR}/reference_aux_compare.cmake)
endforeach()
