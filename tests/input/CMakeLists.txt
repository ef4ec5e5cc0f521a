# Hostile inputs through the command line (README, "Hostile input"): files that
# are not regular files, files far larger than what they hold, and the text
# details of both readers. Each script works in its own folder under the build
# tree and removes it; 77 means skipped (no mkfifo here).
set(input_dir ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME input.special_files
  COMMAND bash ${input_dir}/special_inputs.sh $<TARGET_FILE:raycast> ${CMAKE_CURRENT_BINARY_DIR}/special)
# Sanitizer builds reserve vast address ranges and resident shadow memory of
# their own: the behaviour is checked there, the memory bounds are not.
set(big_mode "")
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  set(big_mode sanitized)
endif()
add_test(NAME input.big_files
  COMMAND bash ${input_dir}/big_inputs.sh $<TARGET_FILE:raycast> ${CMAKE_CURRENT_BINARY_DIR}/big ${big_mode})
add_test(NAME input.text_details
  COMMAND python3 ${input_dir}/text_details.py $<TARGET_FILE:raycast> ${CMAKE_CURRENT_BINARY_DIR}/text)
set_tests_properties(input.special_files PROPERTIES SKIP_RETURN_CODE 77)
