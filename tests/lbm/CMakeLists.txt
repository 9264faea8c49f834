# Tests of lbm/: unit tests, equivalence, physics validation at fast resolutions.
softsand_add_test_exe(test_lbm
  test_d3q19.cpp
  test_lattice.cpp
  test_poiseuille.cpp
  test_taylor_green.cpp
  test_input.cpp
  test_flux.cpp
  test_collision_table.cpp
  test_single.cpp
  test_kernel_bounce_back.cpp
)
target_link_libraries(test_lbm PRIVATE softsand_lbm softsand_studies)
