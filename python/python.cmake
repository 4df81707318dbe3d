# The Python module (issue 17), included from the top CMakeLists so it sees the same source
# properties (the AVX2 file's flags). Built for Debian's /usr/bin/python3 (the interpreter that
# has numpy, nibabel and pytest) when pybind11 and numpy are found for it; otherwise skipped
# with a message. Output: build/<preset>/python/dasray, the folder to put on PYTHONPATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
if(Python3_FOUND)
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND OR NOT pybind11_FOUND)
  message(STATUS "dasray Python module: skipped (needs pybind11 and numpy for ${Python3_EXECUTABLE}; "
                 "scripts/install-deps.sh installs them)")
  return()
endif()
message(STATUS "dasray Python module: for ${Python3_EXECUTABLE} (pybind11 ${pybind11_VERSION})")

# The extension links the static library, so the library is built position-independent (with
# -fno-semantic-interposition, so GCC still inlines within a file as it does without -fPIC).
# The module reuses the CLI's option definitions (apps/common: dasray_app_common, built
# position-independent), so a keyword argument is checked exactly as its flag is.
set_target_properties(dasray PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(dasray PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-semantic-interposition>)

set(dasray_python_dir ${CMAKE_CURRENT_BINARY_DIR}/python/dasray)
file(GLOB dasray_python_module_sources CONFIGURE_DEPENDS python/src/*.cpp)
pybind11_add_module(dasray_python ${dasray_python_module_sources})
target_link_libraries(dasray_python PRIVATE dasray_app_common Python3::NumPy dasray_warnings)
set_target_properties(dasray_python PROPERTIES OUTPUT_NAME _dasray LIBRARY_OUTPUT_DIRECTORY ${dasray_python_dir})
# The pure-Python half of the package sits beside the extension (copied at configure time;
# editing a .py file re-runs the configure step).
file(GLOB dasray_python_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/python/dasray python/dasray/*.py)
foreach(file ${dasray_python_files})
  configure_file(python/dasray/${file} ${dasray_python_dir}/${file} COPYONLY)
endforeach()

if(DASRAY_BUILD_TESTS)
  # pytest from Debian's python3-pytest, run by ctest; the tests skip the parts whose real scans
  # or optional packages are missing, with a message.
  add_test(NAME python_pytest
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/tests)
  # RUN_SERIAL: test_threads times Ctrl-C's latency, which a test running beside it would stretch.
  set_tests_properties(python_pytest PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}/python;DASRAY_CLI=$<TARGET_FILE:dasray_cli>;DASRAY_SHARED_DATA=${DASRAY_SHARED_DATA};DASRAY_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}")
endif()
