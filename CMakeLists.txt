cmake_minimum_required(VERSION 3.25)
project(softsand VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SOFTSAND_BUILD_TESTS "Build the doctest suite" ON)
option(SOFTSAND_NATIVE "Compile for the host CPU (-march=native)" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOImage)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Warnings and optimisation flags for our own targets only (not for third-party headers).
add_library(softsand_flags INTERFACE)
target_compile_options(softsand_flags INTERFACE -Wall -Wextra -Wpedantic)
if(SOFTSAND_NATIVE)
  target_compile_options(softsand_flags INTERFACE -march=native)
endif()
# No -ffast-math: results must be reproducible and NaN checks must work.

add_subdirectory(core)
add_subdirectory(dem)
add_subdirectory(lbm)
add_subdirectory(coupling)
add_subdirectory(apps)

if(SOFTSAND_BUILD_TESTS)
  find_package(doctest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
