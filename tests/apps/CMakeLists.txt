# End-to-end tests of the softsand executable.
softsand_add_test_exe(test_apps test_cli.cpp test_ucs.cpp test_verify.cpp test_heleshaw.cpp test_restart.cpp)
add_dependencies(test_apps softsand)
target_link_libraries(test_apps PRIVATE softsand_app)
target_compile_definitions(test_apps PRIVATE SOFTSAND_EXE="$<TARGET_FILE:softsand>"
  SOFTSAND_SOURCE="${PROJECT_SOURCE_DIR}")
