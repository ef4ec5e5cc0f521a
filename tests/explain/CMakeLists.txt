# raycast explain (tests/explain): its bytes are a real render's for random
# pixels of every testcase and of the scenes here, under several option sets
# (explain.bytes.NAME, which also checks the text form and the keyword
# positions); a mesh's face under nested Transforms holds the printed hit
# point (explain.mesh_provenance).
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  return()
endif()
file(GLOB explain_testcases CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/testcases/*.txt)
file(GLOB explain_scenes CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenes/*.txt)
foreach(scene ${explain_testcases} ${explain_scenes})
  get_filename_component(name ${scene} NAME_WE)
  add_test(NAME explain.bytes.${name}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/explain_bytes.py $<TARGET_FILE:raycast> ${scene}
            ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
# explain --json is strict UTF-8 JSON whatever the file names.
add_test(NAME explain.json_names
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/json_names.py $<TARGET_FILE:raycast>
          ${CMAKE_CURRENT_BINARY_DIR}/json_names)
add_test(NAME explain.mesh_provenance
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/explain_mesh.py $<TARGET_FILE:raycast>
          ${CMAKE_CURRENT_SOURCE_DIR}/scenes/nested_mesh.txt)
# raycast diff --list: exactly the changed pixels, in the documented order.
add_test(NAME explain.diff_list
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/diff_list.py $<TARGET_FILE:raycast>
          ${PROJECT_SOURCE_DIR}/testcases/scene09_transforms.txt ${CMAKE_CURRENT_BINARY_DIR})
# --crop: byte for byte the rectangle of the full render (and of its --normals
# and --depth), at the corners, the edges and random places.
foreach(scene scene06_bunny_1k scene09_transforms)
  add_test(NAME explain.crop.${scene}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/crop.py $<TARGET_FILE:raycast>
            ${PROJECT_SOURCE_DIR}/testcases/${scene}.txt ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
