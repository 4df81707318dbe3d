#pragma once
// The packet core against the scalar per-ray reference, shared by packet_core_test and
// packet_bounded_test: the same image, depth map and counters, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "dasray/render.h"

namespace dasray::test {

// Puts the packet core back on, at its automatic target, when a test that changed either ends.
struct Restore {
  ~Restore() {
    set_packet_core(true);
    set_packet_target("auto");
  }
};

// A random 48 x 48 view of a small volume: any direction, zoom 0.8..2.3, step 0.3..1 voxel,
// jitter on even views, two threads.
inline RenderParams random_small_view(std::mt19937& rng, int view) {
  std::uniform_real_distribution<double> u(0, 1);
  RenderParams p;
  p.width = p.height = 48;
  p.camera.azimuth_deg = u(rng) * 360;
  p.camera.elevation_deg = u(rng) * 160 - 80;
  p.camera.zoom = 0.8 + u(rng) * 1.5;
  p.step_voxels = 0.3 + u(rng) * 0.7;
  p.jitter = view % 2 == 0;
  p.threads = 2;
  return p;
}

inline void expect_packet_equals_scalar(const RenderResult& packet, const RenderResult& scalar,
                                        const std::string& what) {
  if (scalar.stats.samples > 0) {
    EXPECT_GT(packet.stats.packet_lane_steps, 0) << what << ": the packet core did not run";
  }
  EXPECT_EQ(scalar.stats.packet_lane_steps, 0) << what;
  EXPECT_EQ(packet.stats.samples, scalar.stats.samples) << what;
  EXPECT_EQ(packet.stats.rays, scalar.stats.rays) << what;
  EXPECT_EQ(packet.stats.terminated_early, scalar.stats.terminated_early) << what;
  EXPECT_EQ(packet.stats.bisection_iterations, scalar.stats.bisection_iterations) << what;
  EXPECT_EQ(packet.depth_mm, scalar.depth_mm) << what;
  ASSERT_EQ(packet.image.pixels.size(), scalar.image.pixels.size()) << what;
  std::size_t differ = 0;
  float worst = 0;
  for (std::size_t i = 0; i < packet.image.pixels.size(); ++i) {
    const float d = std::fabs(packet.image.pixels[i] - scalar.image.pixels[i]);
    differ += d != 0;
    worst = std::max(worst, d);
  }
  EXPECT_EQ(differ, 0u) << what << ": " << differ << " channels differ, worst by " << worst;
}

}  // namespace dasray::test
