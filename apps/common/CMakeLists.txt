# What the CLI, dasray-mpi and the Python module share, built once (position-independent, so
# the Python extension can link it too): `dasray render`'s CLI11 options, the decisions it makes
# once the volume is known (decide_render), volume sources, --view and metric names.
file(GLOB dasray_app_common_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dasray_app_common STATIC ${dasray_app_common_sources})
target_include_directories(dasray_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dasray_app_common PUBLIC dasray CLI11::CLI11 nlohmann_json::nlohmann_json PRIVATE dasray_warnings)
set_target_properties(dasray_app_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
