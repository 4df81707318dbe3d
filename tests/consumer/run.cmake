# Builds and runs tests/consumer one way, as ctest's consumer_* tests do:
#   cmake -DMODE=find_package -DDASRAY_BUILD=<dasray's build dir> -DWORK=<scratch dir> ...
#   cmake -DMODE=add_subdirectory -DSOURCE=<dasray's source dir> -DWORK=<scratch dir> ...
# plus -DGENERATOR, -DCXX and -DLAUNCHER (the compiler launcher, e.g. ccache, or empty).
# find_package installs dasray's build into WORK/prefix first, then builds against that tree;
# add_subdirectory builds dasray again inside the consumer, without GDCM, NIfTI or the server.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code)
  if(NOT code EQUAL 0)
    list(JOIN ARGN " " line)
    message(FATAL_ERROR "consumer (${MODE}): '${line}' failed (${code})")
  endif()
endfunction()

set(here ${CMAKE_CURRENT_LIST_DIR})
# add_subdirectory compiles the whole library again: at -O0 that takes a third of a Release
# build's time, and this test checks the build's wiring, not the library's speed.
if(MODE STREQUAL "find_package")
  set(build_type Release)
else()
  set(build_type Debug)
endif()
set(configure ${CMAKE_COMMAND} -S ${here} -B ${WORK}/build -G ${GENERATOR} -DCMAKE_BUILD_TYPE=${build_type}
  -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER} -DDASRAY_CONSUMER=${MODE})
if(MODE STREQUAL "find_package")
  file(REMOVE_RECURSE ${WORK}/prefix)
  run(${CMAKE_COMMAND} --install ${DASRAY_BUILD} --prefix ${WORK}/prefix)
  run(${configure} -DCMAKE_PREFIX_PATH=${WORK}/prefix)
else()
  run(${configure} -DDASRAY_SOURCE_DIR=${SOURCE} -DDASRAY_WITH_DICOM=OFF -DDASRAY_WITH_NIFTI=OFF)
endif()
run(${CMAKE_COMMAND} --build ${WORK}/build)
run(${WORK}/build/consumer)
