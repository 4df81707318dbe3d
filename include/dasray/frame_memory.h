#pragma once
// Keeps the memory of big frames resident between frames, for a process that renders frame after
// frame (the viewer's server, the benchmarks). A frame's buffers (the float RGBA image and its
// depth: 20 bytes a pixel, 5 MB at 512², 42 MB at 2048x1280) come back from glibc as fresh pages
// the kernel faults in one by one, once they are unmapped or trimmed between frames: ~200 ms of
// a 1-up still at devicePixelRatio 2 outside the ray casting, ~15 ms of a 512² frame in
// `dasray bench` on this VM (page faults are dear under a hypervisor). Serving them from the heap
// and keeping freed memory (up to kKeptFreeBytes) lets the next frame reuse the pages.
#include <cstddef>

namespace dasray {

inline constexpr std::size_t kKeptFreeBytes = std::size_t(256) << 20;
// A 1280x800 still's buffers: image and depth (20 MB), RGB (3 MB), the PNG and the message.
inline constexpr std::size_t kStillFramePrefaultBytes = std::size_t(32) << 20;

// Process-wide malloc settings (glibc; elsewhere nothing): call once, before the first frame.
void keep_frame_memory_resident();

// Faults in `bytes` of the calling thread's heap and frees them, so that thread's first frame
// finds them resident (call on the render thread, before its first frame).
void prefault_frame_memory(std::size_t bytes);

}  // namespace dasray
