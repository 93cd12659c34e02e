#include "tests/support/alloc_guard.hpp"

#include <dlfcn.h>
#include <malloc.h>
#include <pthread.h>

#include <cstdlib>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void __libc_free(void* p);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {

thread_local bool t_armed = false;
thread_local imp::test::GuardCounts t_counts;

inline void count_allocation() {
  if (t_armed) ++t_counts.allocations;
}

template <class Fn>
Fn resolve(const char* name) {
  return reinterpret_cast<Fn>(dlsym(RTLD_NEXT, name));
}

using MutexFn = int (*)(pthread_mutex_t*);
using RwFn = int (*)(pthread_rwlock_t*);
using SpinFn = int (*)(pthread_spinlock_t*);
using CondWaitFn = int (*)(pthread_cond_t*, pthread_mutex_t*);
using CondTimedFn = int (*)(pthread_cond_t*, pthread_mutex_t*, const struct timespec*);

struct RealLocks {
  MutexFn mutex_lock = resolve<MutexFn>("pthread_mutex_lock");
  MutexFn mutex_trylock = resolve<MutexFn>("pthread_mutex_trylock");
  RwFn rd_lock = resolve<RwFn>("pthread_rwlock_rdlock");
  RwFn wr_lock = resolve<RwFn>("pthread_rwlock_wrlock");
  SpinFn spin_lock = resolve<SpinFn>("pthread_spin_lock");
  CondWaitFn cond_wait = resolve<CondWaitFn>("pthread_cond_wait");
  CondTimedFn cond_timedwait = resolve<CondTimedFn>("pthread_cond_timedwait");
};

const RealLocks& real_locks() {
  static const RealLocks locks;
  return locks;
}

// Resolve before main so that no test arms the guard before the pointers exist.
[[maybe_unused]] const RealLocks& g_resolved = real_locks();

inline void count_lock() {
  if (t_armed) ++t_counts.locks;
}

}  // namespace

extern "C" {

void* malloc(std::size_t size) {
  count_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count_allocation();
  return __libc_realloc(p, size);
}
void free(void* p) {
  if (p && t_armed) ++t_counts.frees;
  __libc_free(p);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count_allocation();
  void* p = __libc_memalign(alignment, size);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}

int pthread_mutex_lock(pthread_mutex_t* m) {
  count_lock();
  return real_locks().mutex_lock(m);
}
int pthread_mutex_trylock(pthread_mutex_t* m) {
  count_lock();
  return real_locks().mutex_trylock(m);
}
int pthread_rwlock_rdlock(pthread_rwlock_t* l) {
  count_lock();
  return real_locks().rd_lock(l);
}
int pthread_rwlock_wrlock(pthread_rwlock_t* l) {
  count_lock();
  return real_locks().wr_lock(l);
}
int pthread_spin_lock(pthread_spinlock_t* l) {
  count_lock();
  return real_locks().spin_lock(l);
}
int pthread_cond_wait(pthread_cond_t* c, pthread_mutex_t* m) {
  count_lock();
  return real_locks().cond_wait(c, m);
}
int pthread_cond_timedwait(pthread_cond_t* c, pthread_mutex_t* m, const struct timespec* t) {
  count_lock();
  return real_locks().cond_timedwait(c, m, t);
}

}  // extern "C"

namespace imp::test {

AllocationGuard::AllocationGuard() {
  t_counts = {};
  t_armed = true;
}

AllocationGuard::~AllocationGuard() {
  t_armed = false;
}

GuardCounts AllocationGuard::counts() const {
  return t_counts;
}

GuardPause::GuardPause() : was_armed_(t_armed) {
  t_armed = false;
}

GuardPause::~GuardPause() {
  t_armed = was_armed_;
}

}  // namespace imp::test
