# libFuzzer harnesses for every volume reader (issue 5) and the viewer's protocol (issue 14). Built only in a separate clang
# configure (fuzz/run.sh does this):
#   cmake -S . -B build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DDASRAY_FUZZ=ON \
#         -DDASRAY_BUILD_TESTS=OFF -DDASRAY_BUILD_BENCH=OFF
# The dasray library of that build is compiled with coverage instrumentation and ASan+UBSan;
# GDCM, niftilib, libarchive, tinyxml2 and zlib are Debian's (not instrumented).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DASRAY_FUZZ needs clang for libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

set(dasray_fuzz_sanitizers address,undefined)
set(dasray_fuzz_flags -fno-omit-frame-pointer -g -fno-sanitize=vptr -fno-sanitize-recover=undefined)
target_compile_options(dasray PRIVATE -fsanitize=fuzzer-no-link,${dasray_fuzz_sanitizers} ${dasray_fuzz_flags})
target_link_options(dasray INTERFACE -fsanitize=${dasray_fuzz_sanitizers})

find_package(GDCM REQUIRED)

# dasray_add_fuzzer(reader): fuzz/fuzz_<reader>.cpp -> executable fuzz_<reader>.
function(dasray_add_fuzzer reader)
  add_executable(fuzz_${reader} fuzz_${reader}.cpp)
  target_link_libraries(fuzz_${reader} PRIVATE dasray ZLIB::ZLIB LibArchive::LibArchive dasray_warnings)
  target_include_directories(fuzz_${reader} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer,${dasray_fuzz_sanitizers} ${dasray_fuzz_flags})
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer,${dasray_fuzz_sanitizers})
endfunction()

foreach(reader raw_sidecar nrrd metaimage nifti nifti_gz dicom inv3)
  dasray_add_fuzzer(${reader})
endforeach()
# The viewer's protocol (issue 14): the serve library is instrumented like the readers.
target_compile_options(dasray_serve PRIVATE -fsanitize=fuzzer-no-link,${dasray_fuzz_sanitizers} ${dasray_fuzz_flags})
dasray_add_fuzzer(protocol)
target_link_libraries(fuzz_protocol PRIVATE dasray_serve)
add_custom_target(dasray_fuzzers DEPENDS fuzz_raw_sidecar fuzz_nrrd fuzz_metaimage fuzz_nifti fuzz_nifti_gz
                                         fuzz_dicom fuzz_inv3 fuzz_protocol)

# Writes the seed corpora under fuzz/corpus/ with the library's own writers, GDCM and
# libarchive (run.sh calls it only when asked: the seeds are committed).
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE dasray gdcmMSFF LibArchive::LibArchive dasray_warnings)
target_link_options(fuzz_make_seeds PRIVATE -fsanitize=${dasray_fuzz_sanitizers})
