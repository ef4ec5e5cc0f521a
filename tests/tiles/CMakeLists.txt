# --tile K/N and `raycast merge`: merged tiles are the whole render, byte for
# byte (tiles.NAME.N), and a set that is not one render is refused with its
# reason, losing nothing (tiles.refuse.CASE).
set(merge_equals_full ${CMAKE_CURRENT_SOURCE_DIR}/merge_equals_full.cmake)
function(tile_test name scene n)
  add_test(NAME tiles.${name}.${n}
    COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DSCENE=${PROJECT_SOURCE_DIR}/testcases/${scene}.txt
            -DN=${n} "-DARGS=${ARGN}" -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${name}.${n} -P ${merge_equals_full})
endfunction()
foreach(n 1 2 3 7)
  tile_test(scene09_transforms scene09_transforms ${n})
endforeach()
# Jittered samples (5 is not square) and a grid (4); one-row tiles.
tile_test(scene06_bunny_1k_spp5 scene06_bunny_1k 5 --spp;5;--seed;3)
tile_test(scene07_shine_spp4 scene07_shine 3 --spp;4)
tile_test(scene01_basic_rows scene01_basic 31 --size;40;31)
# Thin bands over many small triangles: a tile's trees hold only what its
# band's rays can reach (its samples half a pixel around their pixels too).
tile_test(scene06_bunny_1k_bands scene06_bunny_1k 50)
tile_test(scene06_bunny_1k_bands_spp5 scene06_bunny_1k 40 --spp;5;--seed;7)
tile_test(scene02_cube_bands_spp4 scene02_cube 30 --spp;4)
# Triangles a third of a pixel across, in two-row bands, 16 jittered samples:
# a tile whose band is cut too tight loses the ones only its samples reach.
add_test(NAME tiles.tiny_triangles_spp16.50
  COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DSCENE=${CMAKE_CURRENT_SOURCE_DIR}/tiny_triangles.txt
          -DN=50 "-DARGS=--spp;16;--seed;5" -DWORK=${CMAKE_CURRENT_BINARY_DIR}/tiny_triangles.50 -P ${merge_equals_full})

set(refuse ${CMAKE_CURRENT_SOURCE_DIR}/merge_refuses.cmake)
set(scene ${PROJECT_SOURCE_DIR}/testcases/scene01_basic.txt)
set(other ${PROJECT_SOURCE_DIR}/testcases/scene03_sphere.txt)
function(refuse_test case exit expect)
  add_test(NAME tiles.refuse.${case}
    COMMAND ${CMAKE_COMMAND} -DRAYCAST=$<TARGET_FILE:raycast> -DSCENE=${scene} -DOTHER_SCENE=${other}
            -DCASE=${case} -DEXIT=${exit} -DEXPECT=${expect}
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/refuse.${case} -P ${refuse})
endfunction()
refuse_test(missing 3 "raycast: error: incomplete: 1 of 3 tiles missing (1)")
refuse_test(twice 3 "@WORK@/1.tile:5:1: error: tile 1/3 overlaps: it is also in @WORK@/1.tile")
refuse_test(other_scene 3 "@WORK@/other.tile:2:1: error: the scene fingerprint '")
refuse_test(other_settings 3
  "@WORK@/other.tile:3:1: error: the settings line 'raycast=${PROJECT_VERSION} real=${RAYCAST_REAL} spp=4 seed=0' does not match")
refuse_test(other_size 3 "@WORK@/other.tile:4:1: error: the image size '64 48' does not match")
refuse_test(other_count 3 "@WORK@/other.tile:5:1: error: the tile count '4' does not match '3' in @WORK@/0.tile")
refuse_test(truncated 3 "@WORK@/cut.tile:1:1: error: holds ")
refuse_test(damaged 3 "@WORK@/damaged.tile:7:1: error: its pixels are not those its header's checksum was made of")
refuse_test(not_a_tile 3 "@WORK@/image.bmp:1:1: error: not a raycast tile file")
refuse_test(edited_rows 3 "@WORK@/edited.tile:6:1: error: expected 'rows ")
refuse_test(unreadable 4 "raycast: error: cannot read '@WORK@/no_such.tile'")

add_test(NAME tiles.band_builds_less
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/band_builds_less.sh $<TARGET_FILE:raycast>
          ${CMAKE_CURRENT_SOURCE_DIR}/tiny_triangles.txt ${CMAKE_CURRENT_BINARY_DIR}/band_builds_less)
