#pragma once
// The volume a frame benchmark renders: DASRAY_BENCH_VOLUME (any file read_volume reads, e.g. the
// Cranium CT resampled with `dasray convert --resample 256,256,256`), or the 256^3 Shepp-Logan
// phantom with a visible note naming the benchmark.
#include <cstdio>
#include <cstdlib>

#include "dasray/io.h"
#include "dasray/phantom.h"
#include "dasray/volume.h"

inline dasray::Volume bench_volume(const char* bench_name) {
  if (const char* path = std::getenv("DASRAY_BENCH_VOLUME")) return dasray::read_volume(path);
  std::fprintf(stderr, "%s: DASRAY_BENCH_VOLUME not set; using the 256^3 Shepp-Logan phantom\n", bench_name);
  return dasray::make_shepp_logan(256);
}
