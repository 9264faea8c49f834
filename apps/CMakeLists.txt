# The softsand command line program. The scene and stage logic is a library so that the
# tests can drive it without the executable.
add_custom_target(softsand_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/version.cpp.in
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/version.cpp -DVERSION=${PROJECT_VERSION}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  COMMENT "git commit for --version")

add_subdirectory(studies)

add_library(softsand_app STATIC
  cli.cpp
  dem_case.cpp
  dem_scene.cpp
  dem_stage.cpp
  scene_check.cpp
  scene_checkpoint.cpp
  stage_progress.cpp
  loading_rise.cpp
  stage_runner.cpp
  wall_shapes.cpp
  fluid_case.cpp
  fluid_stage.cpp
  fluid_scene_stage.cpp
  runner.cpp
  run_folder.cpp
  restart_check.cpp
  export.cpp
  bench.cpp
  plot.cpp
  sweep.cpp
  sweep_common.cpp
  sweep_heleshaw.cpp
  verify.cpp
  verify_scenes.cpp
  verify_statistics.cpp
  verify_writers.cpp
  verify_stability.cpp
  verify_coupled_studies.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
)
add_dependencies(softsand_app softsand_version)
target_compile_definitions(softsand_app PRIVATE SOFTSAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(softsand_app PUBLIC softsand_studies softsand_coupling softsand_dem softsand_lbm softsand_core
  PRIVATE softsand_flags yaml-cpp)

add_executable(softsand main.cpp)
target_link_libraries(softsand PRIVATE softsand_app softsand_flags)

# `cmake --install build --prefix DIR`: DIR/bin/softsand, the cases in DIR/share/softsand/cases
# and the docs in DIR/share/doc/softsand. A case's paths are relative to the case file, so
# the installed cases run from any working directory.
include(GNUInstallDirs)
install(TARGETS softsand RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/cases/ DESTINATION ${CMAKE_INSTALL_DATADIR}/softsand/cases)
# The miniature cases, beside cases/ as in the source tree (cases/ucs_sweep_mini.yaml names one).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/tests/cases/ DESTINATION ${CMAKE_INSTALL_DATADIR}/softsand/tests/cases)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
