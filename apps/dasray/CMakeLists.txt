# The CLI: main.cpp and one cmd_*.cpp per subcommand; `serve` only with DASRAY_BUILD_SERVE.
file(GLOB dasray_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT DASRAY_BUILD_SERVE)
  list(REMOVE_ITEM dasray_cli_sources ${CMAKE_CURRENT_SOURCE_DIR}/cmd_serve.cpp)
endif()
add_executable(dasray_cli ${dasray_cli_sources})
set_target_properties(dasray_cli PROPERTIES OUTPUT_NAME dasray RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(dasray_cli PRIVATE dasray dasray_app_common dasray_bench_harness CLI11::CLI11
  nlohmann_json::nlohmann_json dasray_warnings)
if(DASRAY_BUILD_SERVE)
  target_link_libraries(dasray_cli PRIVATE dasray_serve)
  target_compile_definitions(dasray_cli PRIVATE DASRAY_HAVE_SERVE)
endif()
