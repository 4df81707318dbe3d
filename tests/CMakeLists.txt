find_package(GTest REQUIRED)
include(GoogleTest)

# Where the shared real scans live, if present; tests that need them skip with a message.
set(DASRAY_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of real scans (optional)")

# dasray_add_test(name): builds tests/name.cpp into its own executable and registers each case.
function(dasray_add_test name)
  add_executable(${name} ${name}.cpp test_support.cpp)
  target_link_libraries(${name} PRIVATE dasray GTest::gtest_main nlohmann_json::nlohmann_json dasray_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    DASRAY_SHARED_DATA="${DASRAY_SHARED_DATA}"
    DASRAY_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    DASRAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DASRAY_CLI="$<TARGET_FILE:dasray_cli>"
    DASRAY_PARALLEL_STD=$<BOOL:${DASRAY_PARALLEL_STD}>)  # tests that include src/util/parallel.h
  if(name MATCHES "^serve_")
    target_link_libraries(${name} PRIVATE dasray_serve)
  endif()
  add_dependencies(${name} dasray_cli)
  # Each case carries its executable's name as a label, so CI can run a chosen set (`ctest -L`).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name})
endfunction()

file(GLOB test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(file ${test_files})
  get_filename_component(name ${file} NAME_WE)
  if(name MATCHES "^serve_" AND NOT DASRAY_BUILD_SERVE)
    continue()  # DASRAY_BUILD_SERVE=OFF: no server to test
  endif()
  if(name MATCHES "^dicom_" AND NOT DASRAY_WITH_DICOM)
    continue()  # DASRAY_WITH_DICOM=OFF: no DICOM reader internals to test
  endif()
  dasray_add_test(${name})
endforeach()

# dasray serve, end to end (tests/e2e): node runs them; each exits 77 (skipped, with the reason
# printed) when chromium or the npm packages (npm ci in tests/e2e) are missing.
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE AND DASRAY_BUILD_SERVE)
  foreach(e2e viewer server_robustness server_defaults mpr clinical3d sampling)
    add_test(NAME e2e_${e2e}
      COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/e2e/${e2e}.test.mjs
        --dasray $<TARGET_FILE:dasray_cli> --out ${CMAKE_CURRENT_BINARY_DIR}/e2e-output)
    set_tests_properties(e2e_${e2e} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
  endforeach()
  # The soak (issue 14): 60 s of load on one server; DASRAY_SOAK_SECONDS changes the length.
  set(DASRAY_SOAK_SECONDS 60 CACHE STRING "How long e2e_soak runs")
  add_test(NAME e2e_soak
    COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/e2e/soak.test.mjs --seconds ${DASRAY_SOAK_SECONDS}
      --dasray $<TARGET_FILE:dasray_cli> --out ${CMAKE_CURRENT_BINARY_DIR}/e2e-output)
  # asan_slow: the asan preset leaves it out (its server code runs under ASan in e2e_server_robustness).
  set_tests_properties(e2e_soak PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400 RUN_SERIAL TRUE LABELS "soak;asan_slow")
endif()
# The bench spec parser is the bench harness's (apps/bench); its test links that library.
target_link_libraries(bench_spec_test PRIVATE dasray_bench_harness)
target_compile_definitions(bench_spec_test PRIVATE DASRAY_BENCH_SPECS="${PROJECT_SOURCE_DIR}/bench/specs")

# dasray-mpi end to end (tests/mpi): mpirun with 1..8 ranks, oversubscribed on small machines,
# one at a time; Open MPI refuses root without OMPI_ALLOW_RUN_AS_ROOT(_CONFIRM), which the test sets
# on its mpirun command lines (CI runs as root).
if(TARGET dasray_mpi)
  add_executable(mpi_render_test mpi/mpi_render_test.cpp test_support.cpp)
  target_link_libraries(mpi_render_test PRIVATE dasray GTest::gtest_main nlohmann_json::nlohmann_json dasray_warnings)
  target_include_directories(mpi_render_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set(dasray_mpiexec_preflags ${MPIEXEC_PREFLAGS} --oversubscribe)
  string(REPLACE ";" " " dasray_mpiexec_preflags "${dasray_mpiexec_preflags}")
  target_compile_definitions(mpi_render_test PRIVATE
    DASRAY_SHARED_DATA="${DASRAY_SHARED_DATA}"
    DASRAY_CLI="$<TARGET_FILE:dasray_cli>"
    DASRAY_MPI_CLI="$<TARGET_FILE:dasray_mpi>"
    DASRAY_MPIEXEC="${MPIEXEC_EXECUTABLE}"
    DASRAY_MPIEXEC_NUMPROC_FLAG="${MPIEXEC_NUMPROC_FLAG}"
    DASRAY_MPIEXEC_PREFLAGS="${dasray_mpiexec_preflags}")
  add_dependencies(mpi_render_test dasray_cli dasray_mpi)
  # Under ASan, Open MPI's own allocations (libopen-pal, and MCA plugins already unloaded by
  # MPI_Finalize, so no suppression can name them) are reported as leaks at exit in every rank:
  # leak checking is off for these tests only; ASan's memory-error checks and UBSan stay on.
  if(DASRAY_SANITIZE)
    set(dasray_mpi_test_env ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1")
  endif()
  gtest_discover_tests(mpi_render_test DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE TIMEOUT 600 ${dasray_mpi_test_env})
endif()
# The DICOM reader's internals (src/io_medical/dicom_internal.h) include GDCM's headers.
if(TARGET dicom_wire_test)
  target_link_libraries(dicom_wire_test PRIVATE gdcmMSFF)
endif()
# The crop/clip option parser and the metric names are the apps' (apps/common).
target_link_libraries(ray_clip_test PRIVATE dasray_app_common)
target_link_libraries(metric_names_test PRIVATE dasray_app_common)

# Two programs built on the library as an embedder would (tests/consumer): find_package of an
# installed tree, and add_subdirectory of the source without GDCM, NIfTI or the server. The second
# builds the library again (label consumer; minutes on 2 cores the first time, then incremental).
if(DASRAY_INSTALL)
  foreach(mode find_package add_subdirectory)
    add_test(NAME consumer_${mode}
      COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DDASRAY_BUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
        -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer-${mode} "-DGENERATOR=${CMAKE_GENERATOR}"
        -DCXX=${CMAKE_CXX_COMPILER} "-DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}"
        -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
    set_tests_properties(consumer_${mode} PROPERTIES LABELS consumer TIMEOUT 1500)
  endforeach()
endif()
