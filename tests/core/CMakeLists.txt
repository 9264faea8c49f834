# Tests of core/: units, case files, output formats, checkpoints, parallel determinism.
softsand_add_test_exe(test_core test_units.cpp test_config.cpp test_output.cpp test_parallel_rng.cpp)
target_link_libraries(test_core PRIVATE softsand_core ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS test_core MODULES ${VTK_LIBRARIES})
