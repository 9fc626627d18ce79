#include "canefollow/runtime/resident_memory.hpp"

#include <malloc.h>

namespace canefollow {

bool keep_heap_resident() {
  const bool no_mmap = mallopt(M_MMAP_MAX, 0) == 1;
  const bool no_trim = mallopt(M_TRIM_THRESHOLD, -1) == 1;
  return no_mmap && no_trim;
}

}  // namespace canefollow
