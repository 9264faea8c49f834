# Shared ground: types, units, case files, parallel wrapper, RNG, output and checkpoints.
add_library(softsand_core INTERFACE)
target_include_directories(softsand_core INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(softsand_core INTERFACE Eigen3::Eigen TBB::tbb)
