#include "grid/process_memory.h"

#include <malloc.h>

#include <mutex>

namespace hcpp::grid {

void keepFreedMemoryInHeap() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
  });
}

}  // namespace hcpp::grid
