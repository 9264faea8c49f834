# Resolved LBM-DEM coupling with partially saturated cells.
add_library(softsand_coupling STATIC
  solid_fraction.cpp
  particle_map.cpp
  subcycling.cpp
  coupled_system.cpp
  fracture_area.cpp
  fracture_pattern.cpp
  wall_cells.cpp
)
target_link_libraries(softsand_coupling PUBLIC softsand_dem softsand_lbm PRIVATE softsand_flags VTK::IOImage)
