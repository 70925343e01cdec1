#include "core/base/large_buffers.h"

#include <malloc.h>

namespace ulysse {

void KeepLargeBuffersInHeap() {
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
}

}  // namespace ulysse
