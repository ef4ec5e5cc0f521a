# Numerical stability (the "speed/accuracy trade and numerical stability"
# issue). The scenes in scenes/ are written by gen_scenes.py and committed;
# stability.generated_files_current checks that they are still what it writes.
#
#   stability.translate.*, stability.scale.*   (command line, raycast diff)
#   stability.<case>                           (stability_test.cpp, the library's
#                                               float Image, see its header)
#   stability.threads.*, .accel.*, .rerun.*    (command line, byte for byte)
#   stability.selftest.*                       (the checks reject what they must)
#
# ---------------------------------------------------------------------------
# Translation and scale invariance. base.txt (160x120: spheres, a Triangle, a
# mesh, a Transform, two Planes, a point light) is rendered as written and
# (a) with every coordinate translated by (s, s, s), s = 1e3, 1e5, 1e7, written
#     out exactly (decimal arithmetic in the generator: only the parser rounds);
# (b) inside Transform { Translate s s s }, camera and point light moved;
# (c) with every coordinate and radius scaled by 1e-4, 1e4, 1e-30 and 1e30
#     (and, in double, 1e-100 and 1e100, whose squares are in double's range,
#     and 1e-300, 1e-200, 1e200, 1e300, where the triangle test's products
#     are not: the parser holds the mesh and the Triangle at a power of two of
#     their size under a RangeScale, the sphere test scales by itself), and
#     (d) inside Transform { UniformScale }, camera and point light scaled.
# Each must equal base.txt's image within TOLERANCE 1 level on all but
# MAX_FRACTION 0.1% of the pixels (19 of 19200). Why:
#   Translating by s adds an absolute error of about k u s to every position
#   (u the unit roundoff, k ~ 4 roundings: the written number, o - c, o + t d,
#   p - light). At the objects (distance ~10, 32 degrees over 120 rows) a pixel
#   spans 0.047 units and the objects' radii are ~1, so
#     - a colour moves by ~k u s relative: one level flips where c * 255 lies
#       within 255 k u s of an integer; TOLERANCE 1 absorbs those flips while
#       255 k u s << 1;
#     - a silhouette pixel flips only if its ray passes within k u s of the
#       edge: a share ~ 2 k u s / 0.047 of the ~1500 edge pixels.
#   double (u = 1.1e-16): at s = 1e7, k u s = 4.4e-9: 1e-6 levels and 2e-4
#   expected pixel flips: exactness is expected and measured (0 pixels differ,
#   max difference 0, at every s). Scaling only adds relative errors of a few u.
#   float (u = 6e-8): at s = 1e3, k u s = 2.4e-4 -> 0.06 levels and ~1.5 pixel
#   flips: passes (measured: max 1 level, 0 pixels beyond 1). At s = 1e5 and
#   1e7 the error is 0.5 and 50 pixels: those fail by design of float and are
#   double-only (measured in the float build, see FLOAT_FINDINGS below).
#   The 0.1% budget is the goldens' float budget; stability.selftest.camera_off
#   shows it is tight enough: a camera 0.002 units (1/23 pixel) off at 1e7
#   changes 0.33% of the pixels and is rejected.
#
# FLOAT_FINDINGS (RAYCAST_REAL=float, measured 2026-12; registered in the
# double build only; everything else passes in both builds):
#   stability.translate.raw.1e5     3.72% of pixels off by > 1 level (max 194)
#   stability.translate.raw.1e7    62.85% (max 232: the camera is off by ~1 unit)
#   stability.translate.xform.1e5   1.90% (max 196)
#   stability.translate.xform.1e7  53.61% (max 202)
#   stability.scale.*.1e-100 and beyond  not representable in float (refused)
#   (stability.scale.*.1e-30 and 1e30 were 98-100% off or refused; since the
#   sphere test's scaling and the parser's RangeScale (session 26) they pass
#   in float too, and are registered in both builds.)
#   stability.no_nonfinite_extreme_scales  its scenes from 1e+-100 on are no floats
#   stability.fov_0_01_shading     shading error 0.16 levels, speckle 0.27 levels
#                                  (bounds 1 and 0.05 levels): hit points 1e4
#                                  away carry ~1e-3 of error, so normals jitter
# Passing in float, but with less margin: ground_sphere_horizon's shading error
# is 0.96 levels (bound 1 level): r^2 = 1e12 rounds by up to 2^15 in float,
# which lifts the whole ground by up to 0.03.
#
# Bugs these tests found, fixed since (the tests stay, as regressions):
#   stability.scale.raw.1e-300 .. 1e300 (session 26): a Triangle and a mesh of
#     1e-200 were refused or lost ("triangle has zero area", every face
#     skipped as degenerate), at 1e200 and 1e300 every face was missed (10%
#     of the pixels): the watertight test's products left double's range.
#   stability.scale.raw.1e-100, stability.scale.raw.1e100 and
#     stability.no_nonfinite_extreme_scales: a face normal was
#     normalize(cross(v1 - v0, v2 - v0)), whose squared length overflowed for
#     edges above ~1e77 (normal 0: black) and underflowed below ~1e-77 (normal
#     infinite: white, inf in the framebuffer); normalize() now rescales first
#     when |a|^2 leaves the normal range.
#   stability.spp_mean_of_equal_samples: the mean of N equal samples was not the
#     sample (plain summation), and truncating quantization turned one ulp into
#     one level; samples are now averaged by a running mean.
set(stability_tolerance 1)
set(stability_fraction 0.001)
set(scenes ${CMAKE_CURRENT_SOURCE_DIR}/scenes)
set(work ${CMAKE_CURRENT_BINARY_DIR}/work)
set(compare ${CMAKE_CURRENT_SOURCE_DIR}/compare.cmake)

function(stability_diff name scene_b)
  add_test(NAME stability.${name}
    COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DMODE=diff
            -DSCENE_A=${scenes}/base.txt -DSCENE_B=${scenes}/${scene_b}
            "-DARGS_A=--threads;2" "-DARGS_B=--threads;2" ${ARGN}
            -DTOLERANCE=${stability_tolerance} -DMAX_FRACTION=${stability_fraction}
            -DOUT_DIR=${work} -DNAME=${name} -P ${compare})
endfunction()

set(translations 1e3)
if(NOT RAYCAST_REAL STREQUAL "float")
  list(APPEND translations 1e5 1e7)  # float: see FLOAT_FINDINGS above
endif()
foreach(s ${translations})
  stability_diff(translate.raw.${s} translate_${s}.txt)
  stability_diff(translate.xform.${s} translate_xform_${s}.txt)
endforeach()
set(scales 1e-4 1e4 1e-30 1e30)
if(NOT RAYCAST_REAL STREQUAL "float")
  list(APPEND scales 1e-100 1e100 1e-300 1e-200 1e200 1e300)  # not floats
endif()
foreach(s ${scales})
  stability_diff(scale.raw.${s} scale_${s}.txt)
  stability_diff(scale.xform.${s} scale_xform_${s}.txt)
endforeach()
if(NOT RAYCAST_REAL STREQUAL "float")
  # In float every 1e7 scene is off by a unit or so: this check of the check
  # only means something in double.
  stability_diff(selftest.camera_off selftest_camera_off.txt -DEXPECT=differ)
endif()

# ---------------------------------------------------------------------------
# The library-level cases (stability_test.cpp). Tolerances there are multiples
# of Real's unit roundoff, stated and justified beside each check.
add_executable(stability_test stability_test.cpp)
target_link_libraries(stability_test PRIVATE raycast_lib)
target_include_directories(stability_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(stability_cases
  checkers_detect_faults
  ground_sphere_horizon
  grazing_plane_horizon
  grazing_plane_rolled
  grazing_plane_from_1e_9
  cube_from_outside
  cube_from_inside
  icosphere_from_outside
  icosphere_from_inside
  grid_on_pixel_rays
  fov_179
  fov_0_01
  up_nearly_parallel
  non_square_orientation
  camera_inside_sphere
  shininess_0
  shininess_1e4
  colours_above_one
  zero_and_black_lights
  light_on_surface
  image_1x1
  image_4097x3
  coplanar_and_identical
  spp_mean_of_equal_samples
  no_nonfinite_anywhere
)
# In float these exceed their bounds (findings, see FLOAT_FINDINGS above and the
# comment on each case): registered in the double build only.
set(stability_double_only
  fov_0_01_shading
  no_nonfinite_extreme_scales
)
foreach(case ${stability_cases} ${stability_double_only})
  if(RAYCAST_REAL STREQUAL "float" AND case IN_LIST stability_double_only)
    continue()
  endif()
  add_test(NAME stability.${case}
    COMMAND stability_test --scenes ${scenes} --raycast $<TARGET_FILE:raycast> --work ${work}/${case} ${case})
endforeach()
add_test(NAME stability.cases_registered
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:stability_test> "-DCASES=${stability_cases};${stability_double_only}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_cases.cmake)

# Spheres, a plane and a point light with every length times 1e-200, 1e200
# or 1e300 (beyond float's range: double only): the image of scale 1. Their
# squares leave double's range; the sphere test then scales by powers of
# two, and the light's direction is normalize()d. (Before: spheres hit every
# ray below ~1e-162 and vanished from ~1e154, point lights went dark.)
if(NOT RAYCAST_REAL STREQUAL "float")
  foreach(s 1e-200 1e200 1e300)
    add_test(NAME stability.far_scale.${s}
      COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DMODE=diff
              -DSCENE_A=${scenes}/far_scale_1.txt -DSCENE_B=${scenes}/far_scale_${s}.txt
              "-DARGS_A=--threads;2" "-DARGS_B=--threads;2"
              -DTOLERANCE=${stability_tolerance} -DMAX_FRACTION=${stability_fraction}
              -DOUT_DIR=${work} -DNAME=far_scale.${s} -P ${compare})
  endforeach()
endif()

# A closed mesh squashed 3e14 times in its file and stretched back by its
# Transform is the same mesh in the world, and looks it: no face lost. (The
# t bound took the vertex z for |sy| times it, and refused the top face's
# hits, whose rays' sy is tiny in object space: 30% of the cube's pixels.)
add_test(NAME stability.squashed_mesh
  COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DMODE=diff
          -DSCENE_A=${scenes}/cube_outside_oblique.txt -DSCENE_B=${scenes}/cube_squashed_oblique.txt
          "-DARGS_A=--threads;2" "-DARGS_B=--threads;2"
          -DTOLERANCE=${stability_tolerance} -DMAX_FRACTION=${stability_fraction}
          -DOUT_DIR=${work} -DNAME=squashed_mesh -P ${compare})

# ---------------------------------------------------------------------------
# Ties and edge-on rays are decided the same way on every run, thread count
# and acceleration, on the command line, byte for byte.
foreach(name coplanar grid_bumpy icosphere_outside cube_outside_front translate_1e7)
  set(scene ${scenes}/${name}.txt)
  add_test(NAME stability.threads.${name}
    COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DMODE=bytes -DSCENE_A=${scene}
            "-DARGS_A=--threads;1" "-DARGS_B=--threads;7" -DOUT_DIR=${work} -DNAME=threads.${name} -P ${compare})
  add_test(NAME stability.accel.${name}
    COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DMODE=bytes -DSCENE_A=${scene}
            "-DARGS_A=--accel;none;--threads;2" "-DARGS_B=--accel;bvh;--threads;2"
            -DOUT_DIR=${work} -DNAME=accel.${name} -P ${compare})
  add_test(NAME stability.rerun.${name}
    COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DMODE=bytes -DSCENE_A=${scene}
            "-DARGS_A=--threads;2" "-DARGS_B=--threads;2" -DOUT_DIR=${work} -DNAME=rerun.${name} -P ${compare})
endforeach()
# The byte comparison does reject different images.
add_test(NAME stability.selftest.bytes_differ
  COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DMODE=bytes -DEXPECT=differ
          -DSCENE_A=${scenes}/coplanar.txt "-DARGS_A=--threads;2" "-DARGS_B=--threads;2;--spp;2"
          -DOUT_DIR=${work} -DNAME=selftest.bytes_differ -P ${compare})

# ---------------------------------------------------------------------------
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME stability.generated_files_current
    COMMAND ${CMAKE_COMMAND} -DPYTHON=${Python3_EXECUTABLE} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}
            -DOUT=${work}/generated -P ${CMAKE_CURRENT_SOURCE_DIR}/check_generated.cmake)
endif()
