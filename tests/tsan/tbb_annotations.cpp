// Makes oneTBB's own synchronisation visible to ThreadSanitizer (FFD_TSAN builds only; docs/reliability.md).
//
// Debian's libtbb.so.12 is not instrumented, so TSan sees none of the atomics with which TBB hands a task to a
// worker, joins it, or recycles a task's memory, and reports every parallel loop as a race. This library,
// linked into the TSan test binary ahead of libtbb, restores those happens-before edges at the two places
// TBB exposes them; it hides nothing else (a race in our own code is still reported):
//
// 1. TBB's ITT notifications. Compiled with TBB_USE_PROFILING_TOOLS=2, TBB's headers announce "releasing" on
//    every spawned task and every wait_context decrement and "acquired" after every wait, and libtbb
//    announces them where a worker takes a task. libtbb forwards them to the ITT collector named by
//    INTEL_LIBITTNOTIFY64 (for the groups in INTEL_ITTNOTIFY_GROUPS): that collector is this library, and
//    it turns them into __tsan_release / __tsan_acquire on the same address. The constructor below sets
//    both variables (unless already set) before TBB starts.
// 2. The end of a wait: the last worker decrements the wait_context's counter after its "releasing" notice, and
//    the caller's acquire-load of it is inside libtbb. r1::wait and r1::execute_and_wait repeat that
//    acquire-load here, where TSan sees it, so the caller's later use of the (stack) memory follows the join.
// 3. TBB's small-object pool (the memory of start_for, tree nodes and the like), which passes blocks between
//    threads through its own lock-free lists: r1::deallocate releases the block and r1::allocate acquires
//    it, so the next owner's constructor does not race with the previous owner's last read.
#include <dlfcn.h>
#include <stdlib.h>

#include <atomic>
#include <cstddef>
#include <cstdint>

#include <oneapi/tbb/detail/_task.h>

extern "C" {
void __tsan_acquire(void* addr);
void __tsan_release(void* addr);

// The ITT collector interface (ittnotify_static.c): a library exporting __itt_api_version has each
// function it exports looked up by name, for the groups enabled.
int __itt_api_version() { return 1; }
void __itt_sync_releasing(void* addr) { __tsan_release(addr); }
void __itt_sync_acquired(void* addr) { __tsan_acquire(addr); }
}

namespace {

__attribute__((constructor)) void register_as_itt_collector() {
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&__itt_sync_releasing), &info) != 0 && info.dli_fname != nullptr)
    setenv("INTEL_LIBITTNOTIFY64", info.dli_fname, 0);
  setenv("INTEL_ITTNOTIFY_GROUPS", "sync", 0);
}

template <class F>
F* next(const char* mangled) {
  void* f = dlsym(RTLD_NEXT, mangled);
  if (f == nullptr) abort();  // libtbb without this entry point: the annotations would silently be missing
  return reinterpret_cast<F*>(f);
}

}  // namespace

// Interposed entry points of libtbb (oneapi/tbb/detail/_task.h, _small_object_pool.h), same signatures.
namespace tbb::detail {
namespace {
// d1::wait_context's layout (its members are private): the counter the waiter acquires.
struct WaitContextLayout {
  std::uint64_t version_and_traits;
  std::atomic<std::uint64_t> ref_count;
};
static_assert(sizeof(WaitContextLayout) == sizeof(d1::wait_context), "oneTBB's wait_context changed: update this");
void acquire_join(d1::wait_context& w) {
  (void)reinterpret_cast<WaitContextLayout&>(w).ref_count.load(std::memory_order_acquire);
}
}  // namespace
namespace r1 {

void execute_and_wait(d1::task& t, d1::task_group_context& t_ctx, d1::wait_context& w, d1::task_group_context& w_ctx) {
  using F = void(d1::task&, d1::task_group_context&, d1::wait_context&, d1::task_group_context&);
  static F* const real = next<F>("_ZN3tbb6detail2r116execute_and_waitERNS0_2d14taskERNS2_18task_group_contextERNS2_12wait_contextES6_");
  real(t, t_ctx, w, w_ctx);
  acquire_join(w);
}
void wait(d1::wait_context& w, d1::task_group_context& ctx) {
  using F = void(d1::wait_context&, d1::task_group_context&);
  static F* const real = next<F>("_ZN3tbb6detail2r14waitERNS0_2d112wait_contextERNS2_18task_group_contextE");
  real(w, ctx);
  acquire_join(w);
}

void* allocate(d1::small_object_pool*& pool, std::size_t n, const d1::execution_data& ed) {
  using F = void*(d1::small_object_pool*&, std::size_t, const d1::execution_data&);
  static F* const real = next<F>("_ZN3tbb6detail2r18allocateERPNS0_2d117small_object_poolEmRKNS2_14execution_dataE");
  void* p = real(pool, n, ed);
  __tsan_acquire(p);
  return p;
}
void* allocate(d1::small_object_pool*& pool, std::size_t n) {
  using F = void*(d1::small_object_pool*&, std::size_t);
  static F* const real = next<F>("_ZN3tbb6detail2r18allocateERPNS0_2d117small_object_poolEm");
  void* p = real(pool, n);
  __tsan_acquire(p);
  return p;
}
void deallocate(d1::small_object_pool& pool, void* p, std::size_t n, const d1::execution_data& ed) {
  using F = void(d1::small_object_pool&, void*, std::size_t, const d1::execution_data&);
  static F* const real = next<F>("_ZN3tbb6detail2r110deallocateERNS0_2d117small_object_poolEPvmRKNS2_14execution_dataE");
  __tsan_release(p);
  real(pool, p, n, ed);
}
void deallocate(d1::small_object_pool& pool, void* p, std::size_t n) {
  using F = void(d1::small_object_pool&, void*, std::size_t);
  static F* const real = next<F>("_ZN3tbb6detail2r110deallocateERNS0_2d117small_object_poolEPvm");
  __tsan_release(p);
  real(pool, p, n);
}

}  // namespace r1
}  // namespace tbb::detail
