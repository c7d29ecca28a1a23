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
option(KEEPOUT_BUILD_FUZZ "Build the libFuzzer harnesses of fuzz/ (clang only; make fuzz)" OFF)
# make sanitize (scripts/sanitize.sh): the ASan runtime that the Python tests
# preload into /usr/bin/python3, which was not built with it.
set(KEEPOUT_TEST_PRELOAD "" CACHE FILEPATH "A library the Python tests preload (the sanitizer runtime)")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
# ERFA (Debian liberfa-dev): the sky layer's time scales and ephemerides. It
# ships a pkg-config file and no CMake package.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ERFA REQUIRED IMPORTED_TARGET erfa)

# ---- the library: six layers and the umbrella target -------------------------
# core:     tolerances and input limits, SO(3), cones, the potential, the random-number streams
# control:  the laws, the sliding variable, the paper's bounds, the factory, the safety filter, the attitude
#           estimator (MEKF), the C interface
# sky:      the epoch and its time scales, the orbit, the Sun, the Moon and the Earth seen from the
#           spacecraft, and their interpolated per-step model (docs/sky.md)
# sim:      dynamics, actuators, references, the integrator and the simulator
# campaign: Monte Carlo, sweeps and certify, over problem values
# io:       the scenario schema and loader, the CSV/JSON/table writers
# The CLI, the test suite and the Python module compile in unity batches
# (docs/testing.md, "CI's time"). make lint turns it off: clang-tidy reads
# each file's own compile line.
option(KEEPOUT_UNITY_TARGETS "Compile the CLI, the tests and the Python module in unity batches" ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # tests/layering replays the layers' real compile lines
find_package(Threads REQUIRED)
include(cmake/KeepoutWarnings.cmake)
include(cmake/KeepoutLayers.cmake)
keepout_layer(core
  HEADERS tolerances.hpp limits.hpp platform.hpp result.hpp geometry constraints potential random
  SOURCES src/core/so3.cpp src/core/rng.cpp
  PUBLIC_LIBS Eigen3::Eigen)
keepout_layer(control BELOW core
  HEADERS control estimation keepout.h
  SOURCES src/control/ftsmc.cpp src/control/bounds.cpp src/control/kulumani_lee.cpp src/control/geometric_pd.cpp
          src/control/law.cpp src/control/safety_barrier.cpp src/control/safety_filter.cpp src/estimation/mekf.cpp
          src/control/c_api.cpp src/control/c_api_float.cpp src/control/c_api_common.cpp src/control/c_api_check.cpp
          src/control/decimal.cpp src/control/backup_filter.cpp src/control/backup_barrier.cpp)
# keepout_version() of the C interface (keepout.h).
set_source_files_properties(src/control/c_api_common.cpp PROPERTIES COMPILE_DEFINITIONS KEEPOUT_VERSION="${PROJECT_VERSION}")
# The C interface in double and in float: one body (c_api_body.hpp) included
# once per scalar, so never two of them in one unity batch.
set_source_files_properties(src/control/c_api.cpp src/control/c_api_float.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
keepout_layer(sky BELOW control
  HEADERS sky
  SOURCES src/sky/epoch.cpp src/sky/kepler.cpp src/sky/orbit.cpp src/sky/ephemeris.cpp src/sky/sky_model.cpp
  PRIVATE_LIBS PkgConfig::ERFA)
keepout_layer(sim BELOW sky
  HEADERS dynamics simulation
  SOURCES src/sim/problem.cpp src/sim/reference.cpp src/sim/simulator.cpp src/sim/reaction_wheels.cpp src/sim/sensors.cpp src/sim/sensing.cpp
          src/sim/wheel_allocation.cpp src/sim/actuator.cpp src/sim/wheel_actuator.cpp src/sim/law_stage.cpp
          src/sim/run_metrics.cpp src/sim/environment.cpp src/sim/backup.cpp
  PRIVATE_LIBS fmt::fmt)
keepout_layer(campaign BELOW sim
  HEADERS campaign
  SOURCES src/campaign/dispersion.cpp src/campaign/montecarlo.cpp src/campaign/sweep.cpp src/campaign/workers.cpp src/campaign/check.cpp
          src/campaign/critical_points.cpp
  PUBLIC_LIBS Threads::Threads
  PRIVATE_LIBS fmt::fmt)
keepout_layer(io BELOW campaign
  HEADERS io
  SOURCES src/io/scenario_loader.cpp src/io/output.cpp src/io/output_files.cpp src/io/montecarlo_output.cpp src/io/sweep_grid.cpp
          src/io/reports.cpp
          src/io/schema.cpp src/io/schema_text.cpp src/io/schema_docs.cpp src/io/toml_section.cpp src/io/key_check.cpp src/io/overrides.cpp
          src/io/read_geometry.cpp src/io/read_actuator.cpp src/io/read_reference.cpp src/io/read_controller.cpp src/io/read_settings.cpp src/io/read_sensing.cpp src/io/read_sky.cpp src/io/read_backup.cpp
          src/io/columns.cpp src/io/export.cpp src/io/csv.cpp src/io/profile.cpp src/io/read_text.cpp
  PUBLIC_LIBS nlohmann_json::nlohmann_json
  PRIVATE_LIBS tomlplusplus::tomlplusplus fmt::fmt)

# keepout::keepout: every layer, with the whole include tree.
add_library(keepout INTERFACE)
add_library(keepout::keepout ALIAS keepout)
target_link_libraries(keepout INTERFACE keepout_io)

# ---- the CLI -----------------------------------------------------------------
if(KEEPOUT_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  file(GLOB KEEPOUT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cpp)
  add_executable(keepout_cli ${KEEPOUT_CLI_SOURCES})
  set_target_properties(keepout_cli PROPERTIES OUTPUT_NAME keepout)
  target_link_libraries(keepout_cli PRIVATE keepout CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
  keepout_warnings(keepout_cli)
  # A unity build (the sources in batches of 8): CLI11 is header-only, and its
  # inline functions are then compiled once per batch instead of once per
  # command's file (docs/testing.md, "CI's time").
  set_target_properties(keepout_cli PROPERTIES UNITY_BUILD ${KEEPOUT_UNITY_TARGETS})
  # `keepout plot` finds the figures tool next to itself (apps/figures_tool.hpp):
  # only the install layout's relative path is compiled in, no build-tree path.
  file(RELATIVE_PATH KEEPOUT_PYTHON_REL_INSTALL
    ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/keepout/python)
  target_compile_definitions(keepout_cli PRIVATE KEEPOUT_PYTHON_REL_INSTALL="${KEEPOUT_PYTHON_REL_INSTALL}"
    KEEPOUT_VERSION="${PROJECT_VERSION}")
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
if(KEEPOUT_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# ---- install and exported package --------------------------------------------
list(TRANSFORM KEEPOUT_LAYERS PREPEND keepout_ OUTPUT_VARIABLE KEEPOUT_LAYER_TARGETS)
install(TARGETS keepout ${KEEPOUT_LAYER_TARGETS} EXPORT keepoutTargets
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
