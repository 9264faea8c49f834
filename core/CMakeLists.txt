# Shared ground: types, units, case files, parallel wrapper, RNG, logging, output and
# checkpoints. Only vtk_output.cpp includes VTK and only checkpoint.cpp HDF5: they are slow
# to compile and nothing else needs them.
add_library(softsand_core STATIC
  units.cpp
  config.cpp
  fileio.cpp
  table.cpp
  json_output.cpp
  log.cpp
  signals.cpp
  vtk_output.cpp
  checkpoint.cpp
)
target_include_directories(softsand_core PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(softsand_core PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(softsand_core
  PUBLIC Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp ${VTK_LIBRARIES} ${HDF5_C_LIBRARIES} softsand_flags)
vtk_module_autoinit(TARGETS softsand_core MODULES ${VTK_LIBRARIES})
