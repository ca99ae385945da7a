// The shared operations of a large program on two threads (factorisations, substitutions, products, the
// assembly of K, step lengths): one part on a second thread, the other on the calling one.
#pragma once

#include <exception>
#include <type_traits>
#include <utility>

namespace gcd {
namespace detail {

// The process's one second thread, kept waiting between tasks (TwoThreads.cpp): one task at a time; a caller
// that finds it busy (another caller's task, or a task that itself asks for two threads) runs its task itself.
/// Hands `task(arg)` to the second thread; false, nothing handed, when it is busy.
bool postToSecondThread(void (*task)(void*), void* arg);
/// Waits for the task handed by postToSecondThread; returns what it threw, if anything.
std::exception_ptr waitForSecondThread();

}  // namespace detail

/// Runs `other` on a second thread and `here` on the calling one; returns when both are done and rethrows
/// what either threw (here's first). When the second thread is busy, both run here, `other` first. The
/// second thread is the process's persistent one (TwoThreads.cpp): handing it a task and waiting for it
/// costs ≈ 1 µs, where starting a std::thread per call cost ≈ 48 µs on this project's machine — as much as a
/// small program's substitution gains from a second thread.
template <class Other, class Here>
void onTwoThreads(Other&& other, Here&& here) {
  using Task = std::remove_reference_t<Other>;
  auto call = [](void* task) { (*static_cast<Task*>(task))(); };
  if (!detail::postToSecondThread(call, const_cast<void*>(static_cast<const void*>(&other)))) {
    other();
    here();
    return;
  }
  std::exception_ptr hereError;
  try {
    here();
  } catch (...) {
    hereError = std::current_exception();
  }
  const std::exception_ptr otherError = detail::waitForSecondThread();
  if (hereError) std::rethrow_exception(hereError);
  if (otherError) std::rethrow_exception(otherError);
}

}  // namespace gcd
