cmake_minimum_required(VERSION 3.25)
project(keepout VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(KEEPOUT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(KEEPOUT_BUILD_BENCH "Build the Google Benchmark targets" ON)
option(KEEPOUT_BUILD_APPS "Build the keepout command-line program" ON)
option(KEEPOUT_BUILD_PYTHON "Build the Python package keepout (pybind11 extension + pure-Python modules)" ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)

# ---- the library -------------------------------------------------------------
add_library(keepout
  src/ftsmc.cpp
  src/bounds.cpp
  src/so3.cpp
  src/simulator.cpp
  src/scenario_loader.cpp
  src/output.cpp
  src/dispersion.cpp
  src/montecarlo.cpp
  src/montecarlo_output.cpp
  src/critical_points.cpp
  src/sweep.cpp
  src/reference.cpp
  src/kulumani_lee.cpp
  src/geometric_pd.cpp
  src/controllers.cpp
)
add_library(keepout::keepout ALIAS keepout)
target_include_directories(keepout PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(Threads REQUIRED)
target_link_libraries(keepout PUBLIC Eigen3::Eigen Threads::Threads PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json fmt::fmt)
target_compile_options(keepout PRIVATE -Wall -Wextra -Wpedantic)
set_target_properties(keepout PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---- the CLI -----------------------------------------------------------------
if(KEEPOUT_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  file(GLOB KEEPOUT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cpp)
  add_executable(keepout_cli ${KEEPOUT_CLI_SOURCES})
  set_target_properties(keepout_cli PROPERTIES OUTPUT_NAME keepout)
  target_link_libraries(keepout_cli PRIVATE keepout CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
  target_compile_options(keepout_cli PRIVATE -Wall -Wextra)
  # `keepout plot` runs the figures tool from this build's Python package.
  target_compile_definitions(keepout_cli PRIVATE
    KEEPOUT_PYTHON="/usr/bin/python3"
    KEEPOUT_PYTHON_BUILD_DIR="${PROJECT_BINARY_DIR}/python"
    KEEPOUT_PYTHON_SOURCE_DIR="${PROJECT_SOURCE_DIR}/python")
  install(TARGETS keepout_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# ---- tests and benchmarks ----------------------------------------------------
if(KEEPOUT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KEEPOUT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(KEEPOUT_BUILD_PYTHON)
  add_subdirectory(python)  # after tests: python.pytest needs enable_testing()
endif()

# ---- install and exported package --------------------------------------------
install(TARGETS keepout EXPORT keepoutTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/keepout DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT keepoutTargets NAMESPACE keepout:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/keepout)
configure_package_config_file(cmake/keepoutConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/keepoutConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/keepout)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/keepoutConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/keepoutConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/keepoutConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/keepout)
