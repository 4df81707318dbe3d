#include "dasray/frame_memory.h"

#include <memory>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace dasray {

void keep_frame_memory_resident() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_MAX, 0);  // no allocation is its own mapping (freed, it would be unmapped)
  mallopt(M_TRIM_THRESHOLD, static_cast<int>(kKeptFreeBytes));
#endif
}

void prefault_frame_memory(std::size_t bytes) {
  const std::unique_ptr<char[]> block(new char[bytes]);
  volatile char* touch = block.get();  // volatile: the writes (and so the block) are not elided
  for (std::size_t i = 0; i < bytes; i += 4096) touch[i] = 0;
}

}  // namespace dasray
