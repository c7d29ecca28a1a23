find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB KEEPOUT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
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
set_target_properties(keepout_tests PROPERTIES UNITY_BUILD ON)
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
# The C interface (include/keepout/keepout.h) from a C99 program: the C++
# side writes each case's inputs and torques, the C program reproduces them
# (tests/capi/test_capi.c).
enable_language(C)
add_executable(keepout_capi_reference capi/capi_reference.cpp)
keepout_warnings(keepout_capi_reference)
target_link_libraries(keepout_capi_reference PRIVATE keepout)
add_executable(keepout_capi_test capi/test_capi.c)
target_link_libraries(keepout_capi_test PRIVATE keepout_control m)
set_target_properties(keepout_capi_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  LINKER_LANGUAGE CXX)
keepout_warnings(keepout_capi_test)
target_compile_definitions(keepout_capi_test PRIVATE KEEPOUT_EXPECTED_VERSION="${PROJECT_VERSION}")
add_test(NAME capi.reference COMMAND keepout_capi_reference ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/capi)
set_tests_properties(capi.reference PROPERTIES FIXTURES_SETUP capi_reference)
add_test(NAME capi.c99 COMMAND keepout_capi_test ${CMAKE_CURRENT_BINARY_DIR}/capi)
set_tests_properties(capi.c99 PROPERTIES FIXTURES_REQUIRED capi_reference)
