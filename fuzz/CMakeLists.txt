# make fuzz (scripts/fuzz.sh): libFuzzer harnesses, built only with
# -DKEEPOUT_BUILD_FUZZ=ON and clang, whose CMAKE_CXX_FLAGS instrument the
# library (-fsanitize=fuzzer-no-link plus the sanitizers).
add_executable(keepout_fuzz_scenario fuzz_scenario.cpp)
keepout_warnings(keepout_fuzz_scenario)
target_link_libraries(keepout_fuzz_scenario PRIVATE keepout)
target_link_options(keepout_fuzz_scenario PRIVATE -fsanitize=fuzzer)
add_executable(keepout_fuzz_profile fuzz_profile.cpp)
keepout_warnings(keepout_fuzz_profile)
target_link_libraries(keepout_fuzz_profile PRIVATE keepout)
target_link_options(keepout_fuzz_profile PRIVATE -fsanitize=fuzzer)
# The C interface: one harness, both scalars (a translation unit each, kept
# out of the unity build, which would include keepout.h once for both).
add_executable(keepout_fuzz_capi fuzz_capi.cpp fuzz_capi_float.cpp)
keepout_warnings(keepout_fuzz_capi)
target_link_libraries(keepout_fuzz_capi PRIVATE keepout_control)
target_link_options(keepout_fuzz_capi PRIVATE -fsanitize=fuzzer)
set_source_files_properties(fuzz_capi.cpp fuzz_capi_float.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
