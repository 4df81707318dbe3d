cmake_minimum_required(VERSION 3.25)
project(dasray VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(is_top_level ${PROJECT_IS_TOP_LEVEL})
option(DASRAY_BUILD_TESTS "Build the GoogleTest suite" ${is_top_level})
option(DASRAY_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ${is_top_level})
option(DASRAY_BUILD_PYTHON "Build the Python module when pybind11 and numpy are found (python/)" ${is_top_level})
option(DASRAY_WERROR "Treat warnings as errors" OFF)
option(DASRAY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DASRAY_TSAN "Build with ThreadSanitizer (the tsan preset)" OFF)
option(DASRAY_COVERAGE "Build with gcov line coverage (the coverage preset)" OFF)
# TSan cannot see inside Debian's uninstrumented libtbb, so its builds run the library's loops on
# plain std::threads instead (src/util/parallel.h).
option(DASRAY_PARALLEL_STD "Run parallel loops on std::thread instead of oneTBB (on by default with DASRAY_TSAN)" ${DASRAY_TSAN})

find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

# Warnings and sanitizers travel through an INTERFACE target, not global flags.
add_library(dasray_warnings INTERFACE)
# GCC 12 reports a false -Wrestrict on `"literal" + std::string&&` (GCC PR 105651), which
# error messages use everywhere; it is fixed in GCC 13.
target_compile_options(dasray_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>
  $<$<BOOL:${DASRAY_WERROR}>:-Werror>)
if(DASRAY_SANITIZE)
  target_compile_options(dasray_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(dasray_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(DASRAY_TSAN)
  target_compile_options(dasray_warnings INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(dasray_warnings INTERFACE -fsanitize=thread)
endif()
if(DASRAY_COVERAGE)
  target_compile_options(dasray_warnings INTERFACE --coverage)
  target_link_options(dasray_warnings INTERFACE --coverage)
endif()

# One source folder per stage; new files are picked up without editing this list.
file(GLOB_RECURSE dasray_sources CONFIGURE_DEPENDS src/*.cpp)
# The AVX2 kernels are compiled for that target alone and picked at run time
# (src/render/simd/dispatch.cpp); contraction stays off so they match the scalar path exactly.
set(dasray_simd_source ${CMAKE_CURRENT_SOURCE_DIR}/src/render/simd/trilinear_run_avx2.cpp)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(${dasray_simd_source} PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
else()
  list(REMOVE_ITEM dasray_sources ${dasray_simd_source})
endif()
# The packet core (src/render/packet/) is compiled for each SIMD target by Google Highway and
# dispatched at run time; contraction off keeps it bit-identical to the scalar path.
file(GLOB dasray_packet_sources CONFIGURE_DEPENDS src/render/packet/*.cpp)
set_source_files_properties(${dasray_packet_sources} PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
find_library(HWY_LIBRARY hwy REQUIRED)
find_path(HWY_INCLUDE_DIR hwy/highway.h REQUIRED)
add_library(dasray ${dasray_sources})
add_library(dasray::dasray ALIAS dasray)
if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_compile_definitions(dasray PRIVATE DASRAY_NO_SIMD)
endif()
target_include_directories(dasray PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(dasray SYSTEM PRIVATE ${HWY_INCLUDE_DIR})
target_compile_definitions(dasray PRIVATE DASRAY_PARALLEL_STD=$<BOOL:${DASRAY_PARALLEL_STD}>)
target_link_libraries(dasray PUBLIC TBB::tbb PRIVATE ${HWY_LIBRARY} ZLIB::ZLIB PNG::PNG nlohmann_json::nlohmann_json
  $<BUILD_INTERFACE:dasray_warnings>)
# Medical formats (issue 5): DICOM via GDCM, NIfTI via niftilib, .inv3 via libarchive + tinyxml2.
# Debian's GDCMConfig.cmake needs libgdcm-tools installed; its NIFTIConfig.cmake points at a
# libznz that does not exist, so niftilib is found by hand.
find_package(GDCM REQUIRED)
find_package(LibArchive REQUIRED)
find_package(tinyxml2 CONFIG REQUIRED)
find_path(NIFTI_INCLUDE_DIR nifti2_io.h PATH_SUFFIXES nifti REQUIRED)
find_library(NIFTI2_LIBRARY nifti2 REQUIRED)
find_library(ZNZ_LIBRARY znz REQUIRED)
target_include_directories(dasray SYSTEM PRIVATE ${NIFTI_INCLUDE_DIR})
target_link_libraries(dasray PRIVATE gdcmMSFF ${NIFTI2_LIBRARY} ${ZNZ_LIBRARY} LibArchive::LibArchive
  tinyxml2::tinyxml2)

# dasray serve (issue 8): Boost.Beast (header-only in Boost 1.74) for HTTP + WebSocket,
# libjpeg-turbo for moving frames, and the page under web/ compiled into the binary.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_path(TURBOJPEG_INCLUDE_DIR turbojpeg.h REQUIRED)
find_library(TURBOJPEG_LIBRARY turbojpeg REQUIRED)
file(GLOB dasray_web_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/web
  web/*.html web/*.js web/*.css)
string(REPLACE ";" "," dasray_web_list "${dasray_web_files}")
set(dasray_web_paths ${dasray_web_files})
list(TRANSFORM dasray_web_paths PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/web/)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DSRC_DIR=${CMAKE_CURRENT_SOURCE_DIR}/web "-DFILES=${dasray_web_list}"
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cpp -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_assets.cmake
  DEPENDS ${dasray_web_paths} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_assets.cmake
  COMMENT "Embedding web/ into dasray serve" VERBATIM)
file(GLOB dasray_serve_sources CONFIGURE_DEPENDS apps/dasray/serve/*.cpp)
add_library(dasray_serve STATIC ${dasray_serve_sources} ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cpp)
target_include_directories(dasray_serve PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps/dasray/serve
  PRIVATE ${TURBOJPEG_INCLUDE_DIR})
target_link_libraries(dasray_serve PUBLIC dasray Boost::headers Threads::Threads nlohmann_json::nlohmann_json
  PRIVATE ${TURBOJPEG_LIBRARY} PNG::PNG dasray_warnings)

file(GLOB dasray_cli_sources CONFIGURE_DEPENDS apps/dasray/*.cpp)
# `dasray bench` without --spec runs bench/specs/default.json and plots with
# bench/plot_results.py; both are compiled in so the binary needs no source tree. Editing either
# re-runs the configure step.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/bench/specs/default.json DASRAY_DEFAULT_BENCH_SPEC)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/bench/plot_results.py DASRAY_PLOT_RESULTS_SCRIPT)
configure_file(apps/dasray/bench_assets.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/bench_assets.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS bench/specs/default.json bench/plot_results.py)
set(DASRAY_GENERATED_INCLUDE_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_executable(dasray_cli ${dasray_cli_sources})
target_include_directories(dasray_cli PRIVATE ${DASRAY_GENERATED_INCLUDE_DIR})
set_target_properties(dasray_cli PROPERTIES OUTPUT_NAME dasray)
target_link_libraries(dasray_cli PRIVATE dasray dasray_serve CLI11::CLI11 nlohmann_json::nlohmann_json dasray_warnings)

# dasray-mpi (issue 20): `render` over MPI, one brick per rank, built only when MPI is found;
# the plain dasray binary never links MPI.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  file(GLOB dasray_mpi_sources CONFIGURE_DEPENDS apps/dasray-mpi/*.cpp)
  add_executable(dasray_mpi ${dasray_mpi_sources} apps/dasray/cmd_render.cpp apps/dasray/render_settings.cpp
    apps/dasray/volume_source.cpp apps/dasray/view_presets.cpp apps/dasray/clinical_choice.cpp)
  target_include_directories(dasray_mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/apps/dasray)
  set_target_properties(dasray_mpi PROPERTIES OUTPUT_NAME dasray-mpi)
  target_link_libraries(dasray_mpi PRIVATE dasray MPI::MPI_CXX CLI11::CLI11 nlohmann_json::nlohmann_json dasray_warnings)
else()
  message(STATUS "MPI not found: dasray-mpi is not built")
endif()

if(DASRAY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DASRAY_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DASRAY_FUZZ)
  add_subdirectory(fuzz)
endif()
if(DASRAY_BUILD_PYTHON)
  include(python/python.cmake)
endif()
