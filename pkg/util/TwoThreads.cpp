#include "util/TwoThreads.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <new>
#include <thread>
#include <utility>

#include <pthread.h>

namespace gcd::detail {
namespace {

// How long each side spins before it sleeps: the caller waiting for the task (the two halves of a split are
// balanced, so the wait is short), and the second thread waiting for the next task (the interior-point loop
// hands it the next one between products, solves and factorisations of one iteration, up to a few hundred
// microseconds apart on a small program). Waking a sleeping thread costs far more on this project's virtual
// machine than the small tasks themselves: with 0.1 ms of spinning the two-thread substitutions of stored
// 1,500-disc steps (gcd-solve, 37-46 solves) took 13-22 ms against 9-10 ms on one thread, with 1 ms 4-6 ms
// (the whole solve 35-45 -> 20-26 ms; the column's steps in the engine with two threads 3-5 % faster; the
// 26,000-disc step unchanged). Spinning longer keeps a core busy for nothing when no task comes (between
// steps, or with one thread): at most 1 ms per step here.
constexpr auto kCallerSpin = std::chrono::microseconds(200);
constexpr auto kWorkerSpin = std::chrono::microseconds(1000);

// A spinning thread's hint to the core (x86's pause: less power, the other hardware thread of the core runs).
inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

class Worker {
 public:
  Worker() : thread_([this] { loop(); }) {}
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  bool post(void (*task)(void*), void* arg) {
    bool expected = false;
    if (!busy_.compare_exchange_strong(expected, true, std::memory_order_acquire)) return false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      task_ = task;
      arg_ = arg;
      done_.store(false, std::memory_order_relaxed);
      pending_.store(true, std::memory_order_release);
    }
    wake_.notify_one();
    return true;
  }

  std::exception_ptr wait() {
    const auto until = std::chrono::steady_clock::now() + kCallerSpin;
    while (!done_.load(std::memory_order_acquire) && std::chrono::steady_clock::now() < until) relax();
    if (!done_.load(std::memory_order_acquire)) {
      std::unique_lock<std::mutex> lock(mutex_);
      finished_.wait(lock, [this] { return done_.load(std::memory_order_acquire); });
    }
    std::exception_ptr error = std::exchange(error_, nullptr);  // set by the worker for every task
    busy_.store(false, std::memory_order_release);
    return error;
  }

 private:
  void loop() {
    for (;;) {
      const auto until = std::chrono::steady_clock::now() + kWorkerSpin;
      while (!pending_.load(std::memory_order_acquire) && std::chrono::steady_clock::now() < until) relax();
      void (*task)(void*) = nullptr;
      void* arg = nullptr;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return pending_.load(std::memory_order_relaxed); });
        pending_.store(false, std::memory_order_relaxed);
        task = task_;
        arg = arg_;
      }
      std::exception_ptr error;
      try {
        task(arg);
      } catch (...) {
        error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = error;
        done_.store(true, std::memory_order_release);
      }
      finished_.notify_one();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  std::atomic<bool> busy_{false};     // a task handed and not yet waited for
  std::atomic<bool> pending_{false};  // handed, not yet taken by the thread
  std::atomic<bool> done_{false};     // the task handed has finished
  void (*task_)(void*) = nullptr;
  void* arg_ = nullptr;
  std::exception_ptr error_;
  std::thread thread_;  // last: started once the members it uses exist
};

// Started at the first task and never destroyed: at exit it sleeps (or spins on its own atomics) until the
// process ends, so no destructor of another static object can pull anything from under it. A child forked
// after that (Python's multiprocessing) has no second thread and starts its own at its first task.
std::atomic<Worker*> theWorker{nullptr};
std::mutex startMutex;

void forgetWorkerInChild() {
  theWorker.store(nullptr, std::memory_order_relaxed);
  new (&startMutex) std::mutex;  // unlocked, whatever the forking thread held
}

Worker& worker() {
  if (Worker* w = theWorker.load(std::memory_order_acquire)) return *w;
  std::lock_guard<std::mutex> lock(startMutex);
  if (theWorker.load(std::memory_order_relaxed) == nullptr) {
    static const bool registered = pthread_atfork(nullptr, nullptr, forgetWorkerInChild) == 0;
    (void)registered;
    theWorker.store(new Worker, std::memory_order_release);  // NOLINT: never destroyed (above)
  }
  return *theWorker.load(std::memory_order_relaxed);
}

}  // namespace

bool postToSecondThread(void (*task)(void*), void* arg) { return worker().post(task, arg); }

std::exception_ptr waitForSecondThread() { return worker().wait(); }

}  // namespace gcd::detail
