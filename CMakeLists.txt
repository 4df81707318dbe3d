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
option(DASRAY_BUILD_APPS "Build the CLI, dasray-mpi and the libraries under apps/ (needs CLI11)" ${is_top_level})
option(DASRAY_BUILD_SERVE "Build dasray serve (apps/serve/: needs Boost.Beast and libjpeg-turbo)" ON)
option(DASRAY_WITH_DICOM "Read DICOM with GDCM (OFF: the DICOM readers throw unsupported)" ON)
option(DASRAY_WITH_NIFTI "Read and write NIfTI with niftilib (OFF: they throw unsupported)" ON)
option(DASRAY_INSTALL "Install dasray::dasray (headers, library, CMake package)" ${is_top_level})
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
if(DASRAY_BUILD_APPS)
  find_package(CLI11 CONFIG REQUIRED)
endif()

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
  target_compile_definitions(dasray_warnings INTERFACE DASRAY_COVERAGE=1)  # guarded_child.cpp flushes its child
endif()

# One source folder per stage; new files are picked up without editing this list.
file(GLOB_RECURSE dasray_sources CONFIGURE_DEPENDS src/*.cpp)
# DICOM and NIfTI are optional for embedders: without them, src/io_medical/without/ stands in.
list(FILTER dasray_sources EXCLUDE REGEX "/src/io_medical/without/")
if(NOT DASRAY_WITH_DICOM)
  list(FILTER dasray_sources EXCLUDE REGEX "/src/io_medical/dicom_[a-z]+\\.cpp$")
  list(APPEND dasray_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/io_medical/without/without_dicom.cpp)
endif()
if(NOT DASRAY_WITH_NIFTI)
  list(FILTER dasray_sources EXCLUDE REGEX "/src/io_medical/nifti\\.cpp$")
  list(APPEND dasray_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/io_medical/without/without_nifti.cpp)
endif()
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
if(DASRAY_FUZZ)
  # The fuzz build keeps ASan on the packet core but not UBSan: no harness reaches it (they read
  # files and messages, they never render), and clang's UBSan checks at -O2 on its inlined
  # Highway code took 5-12 minutes a file, most of CI's fuzz step (16 s a file with ASan alone).
  # The asan preset runs it under UBSan with the whole test suite.
  set_property(SOURCE ${dasray_packet_sources} APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize=undefined)
endif()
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
find_package(LibArchive REQUIRED)
find_package(tinyxml2 CONFIG REQUIRED)
target_link_libraries(dasray PRIVATE LibArchive::LibArchive tinyxml2::tinyxml2)
if(DASRAY_WITH_DICOM)
  find_package(GDCM REQUIRED)
  target_link_libraries(dasray PRIVATE gdcmMSFF)
endif()
if(DASRAY_WITH_NIFTI)
  find_path(NIFTI_INCLUDE_DIR nifti2_io.h PATH_SUFFIXES nifti REQUIRED)
  find_library(NIFTI2_LIBRARY nifti2 REQUIRED)
  find_library(ZNZ_LIBRARY znz REQUIRED)
  target_include_directories(dasray SYSTEM PRIVATE ${NIFTI_INCLUDE_DIR})
  target_link_libraries(dasray PRIVATE ${NIFTI2_LIBRARY} ${ZNZ_LIBRARY})
endif()

# The apps and the libraries they share (apps/CMakeLists.txt). MPI is found here so tests/ sees
# mpiexec too; dasray-mpi is built only when it is found.
if(DASRAY_BUILD_APPS)
  find_package(MPI COMPONENTS CXX)
  add_subdirectory(apps)
endif()

# The CMake package (tests/consumer builds on it): find_package(dasray) gives dasray::dasray.
# export() also writes dasrayTargets.cmake into this build tree, for a consumer that points
# CMAKE_PREFIX_PATH at the build rather than an install.
if(DASRAY_INSTALL)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  set(dasray_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/dasray)
  # dasray_warnings travels too: a sanitized build hands its link options on to consumers.
  install(TARGETS dasray dasray_warnings EXPORT dasrayTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/dasray DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT dasrayTargets NAMESPACE dasray:: DESTINATION ${dasray_cmake_dir})
  export(EXPORT dasrayTargets NAMESPACE dasray:: FILE ${PROJECT_BINARY_DIR}/dasrayTargets.cmake)
  configure_package_config_file(cmake/dasrayConfig.cmake.in ${PROJECT_BINARY_DIR}/dasrayConfig.cmake
    INSTALL_DESTINATION ${dasray_cmake_dir})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/dasrayConfigVersion.cmake COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/dasrayConfig.cmake ${PROJECT_BINARY_DIR}/dasrayConfigVersion.cmake
    DESTINATION ${dasray_cmake_dir})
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
