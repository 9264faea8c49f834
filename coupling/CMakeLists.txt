# Resolved LBM-DEM coupling with partially saturated cells (issue: coupling).
add_library(softsand_coupling INTERFACE)
target_link_libraries(softsand_coupling INTERFACE softsand_dem softsand_lbm)
