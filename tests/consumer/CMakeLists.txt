# A program built on dasray the two ways an embedder would: find_package of an installed tree
# (DASRAY_CONSUMER=find_package, CMAKE_PREFIX_PATH at the install) or add_subdirectory of the
# source (DASRAY_CONSUMER=add_subdirectory, DASRAY_SOURCE_DIR at the checkout). ctest builds and
# runs both (tests/CMakeLists.txt); the program renders a phantom and checks the image.
cmake_minimum_required(VERSION 3.25)
project(dasray_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(DASRAY_CONSUMER STREQUAL "add_subdirectory")
  # An embedder: no tests, benchmarks, Python or server of dasray's own.
  set(DASRAY_BUILD_SERVE OFF CACHE BOOL "" FORCE)
  add_subdirectory(${DASRAY_SOURCE_DIR} dasray EXCLUDE_FROM_ALL)
else()
  find_package(dasray 0.1 CONFIG REQUIRED)
endif()
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE dasray::dasray)
if(DEFINED DASRAY_WITH_DICOM AND NOT DASRAY_WITH_DICOM)
  target_compile_definitions(consumer PRIVATE CONSUMER_WITHOUT_DICOM)
endif()
