# One doctest executable per module; each test case becomes its own ctest entry.
include(doctest)  # from doctest-dev: doctest_discover_tests

add_library(softsand_test_main STATIC test_main.cpp)
target_link_libraries(softsand_test_main PUBLIC doctest::doctest TBB::tbb)

function(softsand_add_test_exe name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE softsand_test_main softsand_flags)
  doctest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    PROPERTIES ENVIRONMENT "SOFTSAND_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endfunction()

add_subdirectory(core)
add_subdirectory(dem)
add_subdirectory(lbm)
add_subdirectory(apps)
add_subdirectory(coupling)
