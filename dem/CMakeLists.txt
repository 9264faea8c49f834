# The discrete element method: particles, contacts, walls, integrator, measurements.
add_library(softsand_dem STATIC
  bonds.cpp
  damage_band.cpp
  contact_law.cpp
  dem_system.cpp
  state_io.cpp
  fields.cpp
  insertion.cpp
  measure.cpp
  particle_io.cpp
  region.cpp
  time_step.cpp
  wall.cpp
)
target_link_libraries(softsand_dem PUBLIC softsand_core PRIVATE softsand_flags)
