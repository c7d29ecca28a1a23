find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB KEEPOUT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The tests of the control layer and below run in keepout_control_tests,
# built without exceptions (below).
set(KEEPOUT_CONTROL_TEST_SOURCES test_capi.cpp test_capi_float.cpp test_control_layer.cpp test_errata.cpp
  test_potential.cpp test_sliding.cpp test_so3.cpp test_so3_manifold.cpp test_backup_filter.cpp)
foreach(f ${KEEPOUT_CONTROL_TEST_SOURCES})
  list(REMOVE_ITEM KEEPOUT_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${f})
endforeach()
add_executable(keepout_tests ${KEEPOUT_TEST_SOURCES})
keepout_warnings(keepout_tests)
target_link_libraries(keepout_tests PRIVATE keepout GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(keepout_tests PRIVATE
  KEEPOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  KEEPOUT_CLI="$<TARGET_FILE:keepout_cli>")
# A unity build, as the CLI's (docs/testing.md): GoogleTest and the library's
# headers once per batch. test_law_contract.cpp compiles alone: its fixture,
# in an anonymous namespace, makes g++ warn (-Wsubobject-linkage) when the
# file is included in a batch.
set_target_properties(keepout_tests PROPERTIES UNITY_BUILD ${KEEPOUT_UNITY_TARGETS})
set_source_files_properties(test_law_contract.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# PRE_TEST: the test list is read when ctest starts, so a build never runs
# the test executable (after each link, under the sanitizers, that run is
# slow, and two builds of one tree then fail with "Text file busy").
gtest_discover_tests(keepout_tests DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 600)
# The bad-input and CLI cases run the real program: shell-level tests.
file(GLOB KEEPOUT_SHELL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(t ${KEEPOUT_SHELL_TESTS})
  get_filename_component(n ${t} NAME_WE)
  add_test(NAME cli.${n} COMMAND bash ${t} $<TARGET_FILE:keepout_cli> ${PROJECT_SOURCE_DIR})
endforeach()
# Under make sanitize, `keepout plot` starts /usr/bin/python3, which loads the
# sanitized extension: the runtime is preloaded there, as for python.pytest.
if(KEEPOUT_TEST_PRELOAD)
  set_tests_properties(cli.plot PROPERTIES
    ENVIRONMENT "LD_PRELOAD=${KEEPOUT_TEST_PRELOAD};ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()
add_test(NAME package.find_package
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/find_package.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
# The layers: each header builds against the layers below alone, and an
# upward include fails to build, on the layers' real compile lines.
add_test(NAME layering.check
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py ${PROJECT_BINARY_DIR} ${KEEPOUT_LAYERS})
set_tests_properties(layering.check PROPERTIES TIMEOUT 600)
# `make docs-schema`: rewrites the key tables of docs/scenario.md from the
# schema (src/io/schema.cpp); test_schema.cpp fails while they are stale.
add_executable(keepout_gen_schema_docs gen_schema_docs.cpp)
keepout_warnings(keepout_gen_schema_docs)
target_link_libraries(keepout_gen_schema_docs PRIVATE keepout)
# ---- the flight build of the control layer (docs/c_api.md, "No exceptions") -----
# The core and control sources again, compiled as a flight build compiles
# them: -fno-exceptions -fno-rtti. The C interface's C99 test (in double and
# in float) and the control layer's C++ tests link this copy, so `make test`
# builds and runs them without exceptions or RTTI.
get_property(KEEPOUT_CORE_SOURCES GLOBAL PROPERTY KEEPOUT_LAYER_SOURCES_core)
get_property(KEEPOUT_CONTROL_SOURCES GLOBAL PROPERTY KEEPOUT_LAYER_SOURCES_control)
add_library(keepout_control_noexcept STATIC ${KEEPOUT_CORE_SOURCES} ${KEEPOUT_CONTROL_SOURCES})
target_include_directories(keepout_control_noexcept PUBLIC ${PROJECT_BINARY_DIR}/layers/control)
target_link_libraries(keepout_control_noexcept PUBLIC Eigen3::Eigen)
target_compile_options(keepout_control_noexcept PUBLIC $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)
keepout_warnings(keepout_control_noexcept)
# Source properties belong to a directory: keepout_version()'s, and the
# scalars' translation units kept out of unity batches (CMakeLists.txt), again here.
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/control/c_api_common.cpp PROPERTIES
  COMPILE_DEFINITIONS KEEPOUT_VERSION="${PROJECT_VERSION}")
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/control/c_api.cpp ${PROJECT_SOURCE_DIR}/src/control/c_api_float.cpp
  test_capi.cpp test_capi_float.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# The tests of the control layer and below, built the same way (GoogleTest
# compiles without exceptions: its EXPECT_THROW is unused here).
add_executable(keepout_control_tests ${KEEPOUT_CONTROL_TEST_SOURCES})
keepout_warnings(keepout_control_tests)
target_link_libraries(keepout_control_tests PRIVATE keepout_control_noexcept GTest::gtest GTest::gtest_main)
gtest_discover_tests(keepout_control_tests DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 600)
# No exception-handling or allocation symbol in the C interface's objects:
# nothing there can throw, and nothing allocates (docs/c_api.md).
add_test(NAME capi.no_throw_symbols
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/capi/check_symbols.sh nm $<TARGET_FILE:keepout_control_noexcept>
          c_api.cpp.o c_api_float.cpp.o c_api_common.cpp.o c_api_check.cpp.o decimal.cpp.o)

# The C interface (include/keepout/keepout.h) from a C99 program: the C++
# side writes each case's inputs and torques, in double and in float, and
# the C program reproduces them in the scalar it was compiled for
# (tests/capi/test_capi.c).
enable_language(C)
add_executable(keepout_capi_reference capi/capi_reference.cpp)
keepout_warnings(keepout_capi_reference)
target_link_libraries(keepout_capi_reference PRIVATE keepout)
add_test(NAME capi.reference COMMAND keepout_capi_reference ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/capi)
set_tests_properties(capi.reference PROPERTIES FIXTURES_SETUP capi_reference)
foreach(scalar double float)
  set(t keepout_capi_test_${scalar})
  add_executable(${t} capi/test_capi.c)
  target_link_libraries(${t} PRIVATE keepout_control_noexcept m)
  set_target_properties(${t} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF LINKER_LANGUAGE CXX)
  keepout_warnings(${t})
  target_compile_definitions(${t} PRIVATE KEEPOUT_EXPECTED_VERSION="${PROJECT_VERSION}"
    $<$<STREQUAL:${scalar},float>:KEEPOUT_REAL_FLOAT>)
  add_test(NAME capi.c99_${scalar} COMMAND ${t} ${CMAKE_CURRENT_BINARY_DIR}/capi)
  set_tests_properties(capi.c99_${scalar} PROPERTIES FIXTURES_REQUIRED capi_reference)
endforeach()
# make flight's checks (scripts/flight.sh), where the cross toolchains are
# installed (scripts/install-deps.sh --flight); skipped, saying so, where not.
add_test(NAME flight.cortex_m7 COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/flight.sh cortex-m7
  ${PROJECT_BINARY_DIR}/flight)
add_test(NAME flight.aarch64 COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/flight.sh aarch64
  ${PROJECT_BINARY_DIR}/flight ${CMAKE_CURRENT_BINARY_DIR}/capi)
set_tests_properties(flight.cortex_m7 flight.aarch64 PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 1200)
set_tests_properties(flight.aarch64 PROPERTIES FIXTURES_REQUIRED capi_reference)
