# The D3Q19 lattice-Boltzmann fluid solver.
add_library(softsand_lbm STATIC
  lattice.cpp
  solver.cpp
  collision_table.cpp
  units.cpp
  stability.cpp
  fields.cpp
  flux.cpp
)
target_link_libraries(softsand_lbm PUBLIC softsand_core PRIVATE softsand_flags)
