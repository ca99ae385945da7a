#include "util/TwoThreads.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace gcd {
namespace {

TEST(TwoThreads, RunsBothPartsOnTwoThreadsAndReturnsWhenBothAreDone) {
  for (int round = 0; round < 1000; ++round) {
    std::thread::id otherThread, hereThread;
    std::vector<int> a(1000, 0), b(1000, 0);
    onTwoThreads(
        [&] {
          otherThread = std::this_thread::get_id();
          for (int& v : a) v = round;
        },
        [&] {
          hereThread = std::this_thread::get_id();
          for (int& v : b) v = -round;
        });
    ASSERT_EQ(a.back(), round);
    ASSERT_EQ(b.back(), -round);
    ASSERT_EQ(hereThread, std::this_thread::get_id());
    ASSERT_NE(otherThread, hereThread);  // the second thread was free: it took the other part
  }
}

TEST(TwoThreads, RethrowsWhatEitherPartThrewAfterBothFinished) {
  std::atomic<bool> otherFinished{false};
  EXPECT_THROW(onTwoThreads([&] { otherFinished = true; }, [] { throw std::runtime_error("here"); }),
               std::runtime_error);
  EXPECT_TRUE(otherFinished);
  bool hereFinished = false;
  EXPECT_THROW(onTwoThreads([] { throw std::logic_error("other"); }, [&] { hereFinished = true; }), std::logic_error);
  EXPECT_TRUE(hereFinished);
  try {  // both threw: here's exception wins
    onTwoThreads([] { throw std::logic_error("other"); }, [] { throw std::runtime_error("here"); });
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "here");
  }
  int sum = 0;  // the second thread still works afterwards
  onTwoThreads([&] { sum += 1; }, [&] { sum += 2; });
  EXPECT_EQ(sum, 3);
}

TEST(TwoThreads, NestedAndConcurrentCallsRunWhatFindsTheSecondThreadBusyOnTheirOwnThread) {
  // A part that itself asks for two threads (the second one is busy running it) and two callers at once.
  std::atomic<int> count{0};
  auto nested = [&] { onTwoThreads([&] { ++count; }, [&] { ++count; }); };
  for (int round = 0; round < 200; ++round) {
    std::thread t([&] { onTwoThreads(nested, nested); });
    onTwoThreads(nested, nested);
    t.join();
  }
  EXPECT_EQ(count, 200 * 8);
}

TEST(TwoThreads, AForkedChildStartsItsOwnSecondThread) {
  int value = 0;
  onTwoThreads([&] { value += 1; }, [&] { value += 1; });  // the parent's second thread exists
  ASSERT_EQ(value, 2);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::thread::id other;
    onTwoThreads([&] { other = std::this_thread::get_id(); }, [] {});  // would hang on the parent's thread
    _exit(other != std::this_thread::get_id() ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace gcd
