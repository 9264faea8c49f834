# End-to-end tests of the softsand executable.
# The miniature runs take minutes on a loaded 2-core machine: a longer timeout.
softsand_add_test_exe(test_apps TIMEOUT 1200 test_cli.cpp test_ucs.cpp test_verify.cpp test_heleshaw.cpp
  test_input_cli.cpp test_input_fuzz.cpp test_restart.cpp test_sweep_heleshaw.cpp test_contact_cli.cpp test_export.cpp)
add_dependencies(test_apps softsand)
target_link_libraries(test_apps PRIVATE softsand_app yaml-cpp)
target_compile_definitions(test_apps PRIVATE SOFTSAND_EXE="$<TARGET_FILE:softsand>"
  SOFTSAND_SOURCE="${PROJECT_SOURCE_DIR}")

# Unit tests of the stage runner and the loader's tables: no run of the executable.
softsand_add_test_exe(test_stage_runner test_stage_runner.cpp test_case_words.cpp)
target_link_libraries(test_stage_runner PRIVATE softsand_app)
