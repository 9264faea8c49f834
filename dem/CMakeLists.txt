# The discrete element method: particles, contacts, walls, integrator, measurements.
add_library(softsand_dem INTERFACE)
target_link_libraries(softsand_dem INTERFACE softsand_core)
