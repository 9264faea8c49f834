# The discrete element method: particles, contacts, walls, integrator, measurements.
add_library(softsand_dem STATIC
  dem_system.cpp
  region.cpp
  wall.cpp
)
target_link_libraries(softsand_dem PUBLIC softsand_core PRIVATE softsand_flags)
