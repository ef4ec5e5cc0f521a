# Runs raycast on one malformed-input case and checks how it fails.
#
#   cmake -DRAYCAST=raycast -DCASE=/abs/NAME.txt -DCWD=/abs/dir -DWORK=/abs/work/NAME -P check_case.cmake
#
# The case file starts with comment lines; those of the form `# KEY: VALUE` set
# the expectation (other comment lines are free text; the header ends at the
# first line that is not a comment):
#
#   expect-exit: N          required: the exit status.
#   expect-error: L:C: error: MSG
#                           the last stderr line must be FILE:L:C: error: MSG...,
#                           i.e. start with `FILE:` and continue with this text
#                           (MSG may be a leading part of the message). FILE is
#                           the scene path exactly as raycast was given it.
#   expect-error-file: P    the error is in file P (relative to the scene's
#                           folder, e.g. mesh/x.obj), so FILE is the scene's
#                           folder as given + "/" + P.
#   expect-warning: TEXT    repeatable: one stderr line before the error that is a
#                           warning containing TEXT. Without it stderr must be
#                           exactly one line.
#   args: ARGS              the command line (default `@SCENE@ @OUT@`).
#   expect-stderr: TEXT     for failures without a position (usage, I/O): the
#                           first stderr line must start with TEXT; on exit 2 the
#                           rest must be the usage text (exactly what `raycast
#                           --help` begins with), otherwise there is no rest.
#   expect-usage: yes       the usage text follows the message whatever the exit
#                           status (an unreadable scene: exit 4 with the usage).
#
# Placeholders in args and expect-stderr: @SCENE@ (the scene path as given, relative
# to CWD), @SCENE_DIR@ (its folder), @OUT@ (an existing file holding known bytes),
# @OUT_DIR@ (its folder, WORK), @NOWHERE@ (a folder in WORK that does not exist).
#
# Every failing case must also leave @OUT@ byte-identical, leave no other file in
# WORK (raycast writes `.NAME.tmp-*` beside OUT and renames it into place), create
# no @NOWHERE@, and print nothing on stdout. A case expecting exit 0 must instead
# replace @OUT@ with a BMP, with still no temporary file left.

cmake_minimum_required(VERSION 3.20)

foreach(var RAYCAST CASE CWD WORK)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check_case.cmake: -D${var}=... is required")
  endif()
endforeach()

# ---- read the expectation -----------------------------------------------------
set(known_keys expect-exit expect-error expect-error-file expect-warning args expect-stderr expect-usage)
set(expect_warning "")
file(STRINGS "${CASE}" header_lines)
foreach(line IN LISTS header_lines)
  if(NOT line MATCHES "^#")
    break()
  endif()
  if(line MATCHES "^# ([a-z-]+): (.*)$")
    set(key "${CMAKE_MATCH_1}")
    set(value "${CMAKE_MATCH_2}")
    if(NOT key IN_LIST known_keys)
      if(key MATCHES "^expect" OR key STREQUAL "arg")
        message(FATAL_ERROR "${CASE}: unknown key '${key}' (known: ${known_keys})")
      endif()
      continue()  # free text that happens to contain a colon
    endif()
    string(REPLACE "-" "_" var "${key}")
    if(key STREQUAL "expect-warning")
      list(APPEND expect_warning "${value}")
    elseif(DEFINED ${var})
      message(FATAL_ERROR "${CASE}: '${key}' given twice")
    else()
      set(${var} "${value}")
    endif()
  endif()
endforeach()
if(NOT DEFINED expect_exit OR NOT expect_exit MATCHES "^[0-9]+$")
  message(FATAL_ERROR "${CASE}: needs `# expect-exit: N`")
endif()
if(DEFINED expect_error AND DEFINED expect_stderr)
  message(FATAL_ERROR "${CASE}: expect-error and expect-stderr exclude each other")
endif()
if(NOT expect_exit EQUAL 0 AND NOT DEFINED expect_error AND NOT DEFINED expect_stderr)
  message(FATAL_ERROR "${CASE}: a failing case needs expect-error or expect-stderr")
endif()
if(DEFINED expect_error_file AND NOT DEFINED expect_error)
  message(FATAL_ERROR "${CASE}: expect-error-file without expect-error")
endif()
if(NOT DEFINED args)
  set(args "@SCENE@ @OUT@")
endif()

# ---- prepare the work folder and an existing output -------------------------------
file(RELATIVE_PATH scene "${CWD}" "${CASE}")
get_filename_component(scene_dir "${scene}" DIRECTORY)
set(out "${WORK}/out.bmp")
set(nowhere "${WORK}/no_such_folder")
get_filename_component(case_name "${CASE}" NAME_WE)
set(sentinel "existing output of malformed.${case_name}: raycast must leave these bytes alone\n")
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
file(WRITE "${out}" "${sentinel}")
file(SHA256 "${out}" sentinel_hash)

macro(substitute text result)
  string(REPLACE "@SCENE@" "${scene}" ${result} "${text}")
  string(REPLACE "@SCENE_DIR@" "${scene_dir}" ${result} "${${result}}")
  string(REPLACE "@OUT@" "${out}" ${result} "${${result}}")
  string(REPLACE "@OUT_DIR@" "${WORK}" ${result} "${${result}}")
  string(REPLACE "@NOWHERE@" "${nowhere}" ${result} "${${result}}")
endmacro()

# Split the template first, then substitute, so paths with blanks stay one argument.
separate_arguments(arg_templates UNIX_COMMAND "${args}")
set(command_args "")
foreach(template IN LISTS arg_templates)
  substitute("${template}" argument)
  list(APPEND command_args "${argument}")
endforeach()

# ---- run ------------------------------------------------------------------------
execute_process(COMMAND ${RAYCAST} ${command_args}  # RAYCAST may be a list: a stand-in with its arguments
                WORKING_DIRECTORY "${CWD}"
                RESULT_VARIABLE status OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr
                TIMEOUT 120)

set(failures "")
macro(fail text)
  string(APPEND failures "\n  - ${text}")
endmacro()

if(NOT "${status}" STREQUAL "${expect_exit}")
  fail("exit status is '${status}', expected ${expect_exit}")
endif()

# stderr as a list of lines (a ';' in a message must not split it).
string(REPLACE ";" "<semicolon>" stderr_escaped "${stderr}")
set(stderr_lines "")
if(NOT stderr STREQUAL "")
  if(NOT stderr MATCHES "\n$")
    fail("stderr does not end with a newline")
  endif()
  string(REGEX REPLACE "\n$" "" stderr_escaped "${stderr_escaped}")
  string(REPLACE "\n" ";" stderr_lines "${stderr_escaped}")
endif()
list(LENGTH stderr_lines stderr_count)

if(DEFINED expect_error)
  if(DEFINED expect_error_file)
    if(scene_dir STREQUAL "")
      set(error_file "${expect_error_file}")
    else()
      set(error_file "${scene_dir}/${expect_error_file}")
    endif()
  else()
    set(error_file "${scene}")
  endif()
  set(wanted "${error_file}:${expect_error}")
  list(LENGTH expect_warning warning_count)
  math(EXPR wanted_count "${warning_count} + 1")
  if(NOT stderr_count EQUAL wanted_count)
    fail("stderr has ${stderr_count} lines, expected ${wanted_count} (${warning_count} warnings, then the error)")
  endif()
  if(stderr_count GREATER 0)
    list(GET stderr_lines -1 last)
    string(REPLACE "<semicolon>" ";" last "${last}")
    string(FIND "${last}" "${wanted}" where)
    if(NOT where EQUAL 0)
      fail("the error line does not start with the expected text\n      expected: ${wanted}\n      actual:   ${last}")
    endif()
    set(before_error "${stderr_lines}")
    list(POP_BACK before_error)
    foreach(warning IN LISTS expect_warning)
      set(found FALSE)
      foreach(line IN LISTS before_error)
        string(REPLACE "<semicolon>" ";" line "${line}")
        string(FIND "${line}" "${warning}" where)
        if(line MATCHES ": warning: " AND where GREATER -1)
          set(found TRUE)
        endif()
      endforeach()
      if(NOT found)
        fail("no warning line before the error contains '${warning}'")
      endif()
    endforeach()
  endif()
elseif(DEFINED expect_stderr)
  substitute("${expect_stderr}" wanted)
  if(stderr_count EQUAL 0)
    fail("stderr is empty, expected a line starting with: ${wanted}")
  else()
    list(GET stderr_lines 0 first)
    string(REPLACE "<semicolon>" ";" first "${first}")
    string(FIND "${first}" "${wanted}" where)
    if(NOT where EQUAL 0)
      fail("the first stderr line does not start with the expected text\n      expected: ${wanted}\n      actual:   ${first}")
    endif()
    string(FIND "${stderr}" "\n" first_end)
    math(EXPR rest_begin "${first_end} + 1")
    string(SUBSTRING "${stderr}" ${rest_begin} -1 rest)
    if(expect_exit EQUAL 2 OR expect_usage)
      # The usage text is what `raycast --help` begins with (up to its first blank line).
      execute_process(COMMAND ${RAYCAST} --help OUTPUT_VARIABLE help RESULT_VARIABLE help_status)
      string(FIND "${help}" "\n\n" usage_end)
      if(NOT help_status EQUAL 0 OR usage_end EQUAL -1)
        fail("`raycast --help` failed or printed no usage block")
      else()
        math(EXPR usage_end "${usage_end} + 1")
        string(SUBSTRING "${help}" 0 ${usage_end} usage_text)
        if(NOT rest STREQUAL usage_text OR NOT rest MATCHES "^usage: raycast ")
          string(REPLACE "\n" "\n      " shown_rest "      ${rest}")
          fail("the lines after the error are not the usage text of `raycast --help`:\n${shown_rest}")
        endif()
      endif()
    elseif(NOT rest STREQUAL "")
      fail("stderr has more than one line")
    endif()
  endif()
else()  # success: only the expected warnings
  list(LENGTH expect_warning warning_count)
  if(NOT stderr_count EQUAL warning_count)
    fail("stderr has ${stderr_count} lines, expected ${warning_count} warnings")
  endif()
  foreach(warning IN LISTS expect_warning)
    string(FIND "${stderr}" "${warning}" where)
    if(where EQUAL -1)
      fail("no warning contains '${warning}'")
    endif()
  endforeach()
endif()

if(NOT expect_exit EQUAL 0 AND NOT stdout STREQUAL "")
  fail("stdout is not empty:\n${stdout}")
endif()

# ---- the existing output and its folder ---------------------------------------
if(NOT EXISTS "${out}")
  fail("the existing output ${out} was removed")
else()
  file(SHA256 "${out}" out_hash)
  if(expect_exit EQUAL 0)
    file(READ "${out}" magic LIMIT 2)
    if(out_hash STREQUAL sentinel_hash OR NOT magic STREQUAL "BM")
      fail("a successful run did not replace ${out} with a BMP")
    endif()
  elseif(NOT out_hash STREQUAL sentinel_hash)
    fail("the existing output ${out} was changed")
  endif()
endif()
file(GLOB leftovers LIST_DIRECTORIES true RELATIVE "${WORK}" "${WORK}/*" "${WORK}/.*")
list(REMOVE_DUPLICATES leftovers)
list(REMOVE_ITEM leftovers "out.bmp")
if(leftovers)
  fail("files left beside the output (temporaries?): ${leftovers}")
endif()
if(EXISTS "${nowhere}")
  fail("the missing output folder ${nowhere} was created")
endif()

string(REPLACE ";" " " shown_args "${RAYCAST};${command_args}")
if(failures)
  # Indented lines are shown as they are (CMake re-wraps the others).
  string(REGEX REPLACE "\n$" "" shown_stderr "${stderr}")
  string(REPLACE "\n" "\n    " shown_stderr "    ${shown_stderr}")
  message(FATAL_ERROR "malformed-check: FAILED ${case_name}${failures}\n"
                      "  command (in ${CWD}): ${shown_args}\n"
                      "  exit status: ${status}\n  stderr:\n${shown_stderr}")
endif()
message(STATUS "malformed-check: ok ${case_name} (exit ${status}): ${stderr}")
