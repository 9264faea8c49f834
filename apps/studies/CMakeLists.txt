# Benchmarks and verification scenes (`softsand bench` and `softsand verify`, and the tests
# that check the same figures): studies built on the physics libraries, kept out of them so
# that dem/, lbm/ and coupling/ hold the models only.
add_library(softsand_studies STATIC
  bench_dem.cpp
  bench_lbm.cpp
  taylor_green.cpp
  bench_coupled.cpp
  verify_coupled.cpp
)
target_link_libraries(softsand_studies PUBLIC softsand_coupling softsand_dem softsand_lbm softsand_core
  PRIVATE softsand_flags)
