# The D3Q19 lattice-Boltzmann fluid solver.
add_library(softsand_lbm INTERFACE)
target_link_libraries(softsand_lbm INTERFACE softsand_core)
