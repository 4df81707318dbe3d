# `dasray bench`'s harness (spec parser, runner, report): cmd_bench and bench_spec_test link it.
# Without --spec it runs bench/specs/default.json and plots with bench/plot_results.py; both are
# compiled in so the binary needs no source tree. Editing either re-runs the configure step.
file(READ ${PROJECT_SOURCE_DIR}/bench/specs/default.json DASRAY_DEFAULT_BENCH_SPEC)
file(READ ${PROJECT_SOURCE_DIR}/bench/plot_results.py DASRAY_PLOT_RESULTS_SCRIPT)
configure_file(bench_assets.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/bench_assets.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/bench/specs/default.json ${PROJECT_SOURCE_DIR}/bench/plot_results.py)
file(GLOB dasray_bench_harness_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dasray_bench_harness STATIC ${dasray_bench_harness_sources})
target_include_directories(dasray_bench_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(dasray_bench_harness PUBLIC dasray_app_common nlohmann_json::nlohmann_json PRIVATE dasray_warnings)
