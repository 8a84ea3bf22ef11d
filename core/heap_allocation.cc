#include "core/heap_allocation.h"

#include <malloc.h>

namespace proca {

void KeepLargeBlocksOnTheHeap() {
  ::mallopt(M_MMAP_MAX, 0);
  ::mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace proca
