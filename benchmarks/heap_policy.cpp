// Heap policy of the benchmark binaries, the same as the `ffd` program's (cli/main.cpp): freed heap memory is
// kept for reuse instead of being returned to the system after every large free. On the virtual machines we
// measure on, a first touch of a page costs ~15 µs, so a level-set warp that frees and reallocates its leaf
// buffers between phases spent a third of its time in page faults. Linked into every benchmark binary.
#include <malloc.h>

namespace {
struct KeepFreedHeapMemory {
  KeepFreedHeapMemory() {
    mallopt(M_TRIM_THRESHOLD, 1 << 30);  // do not shrink the heap below 1 GiB of free space
    mallopt(M_MMAP_THRESHOLD, 1 << 28);  // allocations below 256 MiB come from the (reused) heap
  }
} const keep_freed_heap_memory;
}  // namespace
