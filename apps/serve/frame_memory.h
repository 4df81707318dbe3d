#pragma once
// Keeps the memory of big frames resident between frames. A still frame's buffers (the float
// RGBA image and its depth: 20 bytes a pixel, 42 MB at 2048x1280) are above glibc's largest mmap
// threshold (32 MB), so each frame got fresh pages from the kernel and faulted them in: ~200 ms
// of a 1-up still at devicePixelRatio 2 outside the ray casting. Serving them from the heap and
// keeping freed memory (up to kKeptFreeBytes) lets the next frame reuse the pages.
#include <cstddef>

namespace dasray::serve {

inline constexpr std::size_t kKeptFreeBytes = std::size_t(256) << 20;
// A 1280x800 still's buffers: image and depth (20 MB), RGB (3 MB), the PNG and the message.
inline constexpr std::size_t kStillFramePrefaultBytes = std::size_t(32) << 20;

// Process-wide malloc settings (glibc; elsewhere nothing): call once, before the server starts.
void keep_frame_memory_resident();

// Faults in `bytes` of the calling thread's heap and frees them, so that thread's first frame
// finds them resident (call on the render thread, before its first frame).
void prefault_frame_memory(std::size_t bytes);

}  // namespace dasray::serve
