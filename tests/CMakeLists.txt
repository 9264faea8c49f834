# One doctest executable per module; each test case becomes its own ctest entry.
include(doctest)  # from doctest-dev: doctest_discover_tests

add_library(softsand_test_main STATIC test_main.cpp)
target_link_libraries(softsand_test_main PUBLIC doctest::doctest TBB::tbb)

# Labels: each test file opens a doctest suite, "unit" (seconds in all: `ctest -L unit`),
# "apps" (end-to-end runs of the program); slow validation cases carry "physics". The
# suite becomes the ctest label (label_tests.cmake; doctest's own ADD_LABELS loses cases
# whose names hold a comma). A hung test fails at its timeout: TIMEOUT seconds for every
# case of the executable (default 300).
function(softsand_add_test_exe name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "TIMEOUT" "")
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 300)
  endif()
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE softsand_test_main softsand_flags)
  doctest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    PROPERTIES ENVIRONMENT "SOFTSAND_SOURCE_DIR=${CMAKE_SOURCE_DIR}" TIMEOUT ${arg_TIMEOUT})
  set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(GENERATE OUTPUT ${labels_file} CONTENT
    "set(SOFTSAND_LABEL_EXE \"$<TARGET_FILE:${name}>\")\ninclude(\"${CMAKE_SOURCE_DIR}/tests/label_tests.cmake\")\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
endfunction()

add_subdirectory(core)
add_subdirectory(dem)
add_subdirectory(lbm)
add_subdirectory(apps)
add_subdirectory(coupling)

add_test(NAME "install: the installed program checks an installed case from any folder"
  COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install_check
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_check.cmake)
set_tests_properties("install: the installed program checks an installed case from any folder"
  PROPERTIES LABELS apps TIMEOUT 300)
