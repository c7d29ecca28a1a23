# The Python package `keepout`: the extension module keepout._core (pybind11)
# plus the pure-Python modules, laid out as an importable package at
#   ${PROJECT_BINARY_DIR}/python/keepout/
# so that PYTHONPATH=${PROJECT_BINARY_DIR}/python (or a .pth file holding that
# directory) makes `import keepout` work. See docs/python.md.

find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

set(KEEPOUT_PY_OUT ${PROJECT_BINARY_DIR}/python/keepout)

# ---- the pure-Python files, copied at build time -----------------------------
file(GLOB KEEPOUT_PY_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/keepout/*.py
  ${CMAKE_CURRENT_SOURCE_DIR}/keepout/*.pyi
  ${CMAKE_CURRENT_SOURCE_DIR}/keepout/py.typed)
set(KEEPOUT_PY_COPIES)
foreach(src ${KEEPOUT_PY_SOURCES})
  get_filename_component(fname ${src} NAME)
  add_custom_command(OUTPUT ${KEEPOUT_PY_OUT}/${fname}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${KEEPOUT_PY_OUT}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${KEEPOUT_PY_OUT}/${fname}
    DEPENDS ${src}
    COMMENT "keepout python: ${fname}"
    VERBATIM)
  list(APPEND KEEPOUT_PY_COPIES ${KEEPOUT_PY_OUT}/${fname})
endforeach()
add_custom_target(keepout_python_files ALL DEPENDS ${KEEPOUT_PY_COPIES})

# ---- the extension module ----------------------------------------------------
# NO_EXTRAS: no LTO and no strip, so the module runs the very same object code
# of libkeepout as the CLI (bit-identical results) and builds fast.
pybind11_add_module(_core MODULE NO_EXTRAS keepout/_core.cpp keepout/_bind_scenario.cpp keepout/_bind_run.cpp
  keepout/_bind_montecarlo.cpp keepout/_bind_evaluate.cpp keepout/_bind_so3.cpp keepout/_bind_check.cpp)
target_link_libraries(_core PRIVATE keepout nlohmann_json::nlohmann_json fmt::fmt)
keepout_warnings(_core)
set_target_properties(_core PROPERTIES UNITY_BUILD ${KEEPOUT_UNITY_TARGETS})  # pybind11 parsed once per batch (docs/testing.md)
target_compile_definitions(_core PRIVATE KEEPOUT_VERSION="${PROJECT_VERSION}")
set_target_properties(_core PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${KEEPOUT_PY_OUT}
  LIBRARY_OUTPUT_DIRECTORY_RELEASE ${KEEPOUT_PY_OUT}
  LIBRARY_OUTPUT_DIRECTORY_DEBUG ${KEEPOUT_PY_OUT}
  LIBRARY_OUTPUT_DIRECTORY_RELWITHDEBINFO ${KEEPOUT_PY_OUT}
  LIBRARY_OUTPUT_DIRECTORY_MINSIZEREL ${KEEPOUT_PY_OUT})
add_dependencies(_core keepout_python_files)

# ---- tests -------------------------------------------------------------------
if(KEEPOUT_BUILD_TESTS AND TARGET keepout_cli)
  add_test(NAME python.pytest
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set(env "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python;KEEPOUT_CLI=$<TARGET_FILE:keepout_cli>;KEEPOUT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(KEEPOUT_TEST_PRELOAD)
    # CPython keeps its interned objects to the end, so leaks are not checked here.
    list(APPEND env "LD_PRELOAD=${KEEPOUT_TEST_PRELOAD}" "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 600 ENVIRONMENT "${env}")
endif()

# ---- install: the package next to the installed CLI ----------------------------
# `keepout plot` finds it at <bindir>/../lib/keepout/python (apps/figures_tool.hpp);
# Python users point PYTHONPATH there (docs/python.md).
install(DIRECTORY ${KEEPOUT_PY_OUT} DESTINATION ${CMAKE_INSTALL_LIBDIR}/keepout/python
  PATTERN "__pycache__" EXCLUDE)
