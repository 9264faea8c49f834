# Tests of coupling/: solid fraction, PSM kernel, momentum balance, drag, restart.
softsand_add_test_exe(test_coupling
  test_solid_fraction.cpp
  test_psm.cpp
  test_psm_variants.cpp
  test_psm_single.cpp
  test_particle_map.cpp
  test_psm_fused.cpp
  test_verify.cpp
  test_wall_cells.cpp
  test_psm_interior.cpp
)
target_link_libraries(test_coupling PRIVATE softsand_coupling softsand_studies)

# Not a test: the PSM studies by hand with choices `softsand verify` does not offer (the
# variants, the radius-offset fit, one drag run for callgrind; docs/verify/psm_variants.md).
add_executable(verify_coupled_run verify_coupled_run.cpp)
target_link_libraries(verify_coupled_run PRIVATE softsand_studies softsand_flags)

# The paper's fracture-area measurement (coupling/fracture_area.hpp); reads its PNG back.
softsand_add_test_exe(test_fracture_area test_fracture_area.cpp test_fracture_pattern.cpp)
target_link_libraries(test_fracture_area PRIVATE softsand_coupling VTK::IOImage)
