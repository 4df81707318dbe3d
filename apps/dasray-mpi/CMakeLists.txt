# dasray-mpi (issue 20): `render` over MPI, one brick per rank, built only when MPI is found;
# the plain dasray binary never links MPI (MPI is found at the top, for tests/ too). Its options are dasray render's (dasray_app_common).
if(NOT MPI_CXX_FOUND)
  message(STATUS "MPI not found: dasray-mpi is not built")
  return()
endif()
file(GLOB dasray_mpi_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dasray_mpi ${dasray_mpi_sources})
set_target_properties(dasray_mpi PROPERTIES OUTPUT_NAME dasray-mpi RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(dasray_mpi PRIVATE dasray dasray_app_common MPI::MPI_CXX CLI11::CLI11
  nlohmann_json::nlohmann_json dasray_warnings)
