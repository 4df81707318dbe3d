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
    DASRAY_CLI="$<TARGET_FILE:dasray_cli>")
  add_dependencies(${name} dasray_cli)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(file ${test_files})
  get_filename_component(name ${file} NAME_WE)
  dasray_add_test(${name})
endforeach()

# The bench spec parser lives in the CLI (apps/dasray); its test compiles the sources it needs.
target_sources(bench_spec_test PRIVATE ${PROJECT_SOURCE_DIR}/apps/dasray/bench_spec.cpp
  ${PROJECT_SOURCE_DIR}/apps/dasray/render_settings.cpp)
target_include_directories(bench_spec_test PRIVATE ${PROJECT_SOURCE_DIR}/apps/dasray ${DASRAY_GENERATED_INCLUDE_DIR})
target_compile_definitions(bench_spec_test PRIVATE DASRAY_BENCH_SPECS="${PROJECT_SOURCE_DIR}/bench/specs")
