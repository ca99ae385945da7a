// The shared operations of a large program on two threads (factorisations, substitutions, products, the
// assembly of K, step lengths): one part on a second thread, the other on the calling one.
#pragma once

#include <thread>
#include <utility>

namespace gcd {

/// Runs `other` on a second thread and `here` on the calling one; returns when both are done (also when
/// `here` throws: the second thread is joined first).
template <class Other, class Here>
void onTwoThreads(Other&& other, Here&& here) {
  std::thread thread(std::forward<Other>(other));
  struct Join {
    std::thread& t;
    ~Join() { t.join(); }
  } join{thread};
  here();
}

}  // namespace gcd
