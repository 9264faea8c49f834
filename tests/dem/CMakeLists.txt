# Tests of dem/.
softsand_add_test_exe(test_dem
  test_contact.cpp
  test_contact_laws.cpp
  test_system.cpp
  test_walls.cpp
  test_input.cpp
  test_time_step.cpp
  test_bonds.cpp
)
target_link_libraries(test_dem PRIVATE softsand_dem softsand_studies)

# Manual benchmark driver (not registered with ctest): `softsand bench dem` with the particle
# count, data file, step counts and thread count chosen (dem/README.md's profile recipe).
add_executable(bench_dem_manual bench_dem_main.cpp)
target_link_libraries(bench_dem_manual PRIVATE softsand_studies softsand_flags)
