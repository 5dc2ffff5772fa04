// Locks that say what they guard: Clang's thread-safety attributes as macros, and a mutex that
// carries them. Under Clang, -Wthread-safety (an error in this project, cmake/FdmWarnings.cmake)
// checks at compile time that every GUARDED_BY member is touched only with its mutex held and
// that REQUIRES / EXCLUDES contracts hold at every call; under GCC the macros expand to nothing.
//
//   class Counter {
//    public:
//     void Add() EXCLUDES(mu_) { MutexLock lock(mu_); ++n_; }
//    private:
//     Mutex mu_;
//     int n_ GUARDED_BY(mu_) = 0;
//   };
//
// fdm::Mutex wraps std::mutex because libstdc++'s std::mutex and std::lock_guard carry no
// annotations, so the analysis cannot see them.
//
// Thread-safety: Mutex is the synchronisation; MutexLock is used by the thread that made it.
#pragma once

#include <mutex>

#if defined(__clang__)
#define FDM_THREAD_ANNOTATION_(x) __attribute__((x))
#else
#define FDM_THREAD_ANNOTATION_(x)
#endif

// A type that is a lock (a "capability"), named for messages: CAPABILITY("mutex").
#define CAPABILITY(x) FDM_THREAD_ANNOTATION_(capability(x))
// An RAII type that holds a capability from construction to destruction.
#define SCOPED_CAPABILITY FDM_THREAD_ANNOTATION_(scoped_lockable)
// A data member that may be read or written only with the capability held.
#define GUARDED_BY(x) FDM_THREAD_ANNOTATION_(guarded_by(x))
// A pointer member whose pointee may be touched only with the capability held.
#define PT_GUARDED_BY(x) FDM_THREAD_ANNOTATION_(pt_guarded_by(x))
// Lock order: this capability is taken before / after the ones named.
#define ACQUIRED_BEFORE(...) FDM_THREAD_ANNOTATION_(acquired_before(__VA_ARGS__))
#define ACQUIRED_AFTER(...) FDM_THREAD_ANNOTATION_(acquired_after(__VA_ARGS__))
// The caller must hold the capability (exclusively, or at least shared).
#define REQUIRES(...) FDM_THREAD_ANNOTATION_(requires_capability(__VA_ARGS__))
#define REQUIRES_SHARED(...) FDM_THREAD_ANNOTATION_(requires_shared_capability(__VA_ARGS__))
// The function takes the capability and returns holding it.
#define ACQUIRE(...) FDM_THREAD_ANNOTATION_(acquire_capability(__VA_ARGS__))
#define ACQUIRE_SHARED(...) FDM_THREAD_ANNOTATION_(acquire_shared_capability(__VA_ARGS__))
// The function releases a capability the caller held.
#define RELEASE(...) FDM_THREAD_ANNOTATION_(release_capability(__VA_ARGS__))
#define RELEASE_SHARED(...) FDM_THREAD_ANNOTATION_(release_shared_capability(__VA_ARGS__))
// The function tries to take the capability; holds it when it returns `ok`.
#define TRY_ACQUIRE(...) FDM_THREAD_ANNOTATION_(try_acquire_capability(__VA_ARGS__))
// The caller must not hold the capability (the function takes it itself).
#define EXCLUDES(...) FDM_THREAD_ANNOTATION_(locks_excluded(__VA_ARGS__))
// The function checks at run time that the capability is held.
#define ASSERT_CAPABILITY(x) FDM_THREAD_ANNOTATION_(assert_capability(x))
// The function returns a reference to the capability named.
#define RETURN_CAPABILITY(x) FDM_THREAD_ANNOTATION_(lock_returned(x))
// Turns the analysis off for one function (say why beside it).
#define NO_THREAD_SAFETY_ANALYSIS FDM_THREAD_ANNOTATION_(no_thread_safety_analysis)

namespace fdm {

// A std::mutex the analysis understands. Not recursive.
class CAPABILITY("mutex") Mutex {
 public:
  Mutex() = default;
  Mutex(const Mutex&) = delete;
  Mutex& operator=(const Mutex&) = delete;

  void Lock() ACQUIRE() { mu_.lock(); }
  void Unlock() RELEASE() { mu_.unlock(); }
  bool TryLock() TRY_ACQUIRE(true) { return mu_.try_lock(); }

 private:
  std::mutex mu_;
};

// Holds a Mutex for its scope.
class SCOPED_CAPABILITY MutexLock {
 public:
  explicit MutexLock(Mutex& mu) ACQUIRE(mu) : mu_(mu) { mu_.Lock(); }
  ~MutexLock() RELEASE() { mu_.Unlock(); }
  MutexLock(const MutexLock&) = delete;
  MutexLock& operator=(const MutexLock&) = delete;

 private:
  Mutex& mu_;
};

}  // namespace fdm
