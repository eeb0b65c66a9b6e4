// The mission's camera worker (include/flyloc/mission/worker.hpp): order, failures, cancel.
#include "flyloc/mission/worker.hpp"

#include <gtest/gtest.h>

#include <future>
#include <stdexcept>
#include <vector>

namespace flyloc::mission {
namespace {

TEST(mission_worker, RunsTasksInPushOrder) {
  std::vector<int> done;
  SerialWorker w(3);  // fewer than the tasks: push waits for room
  for (int i = 0; i < 20; ++i) w.push([&done, i] { done.push_back(i); });
  w.wait_idle();
  EXPECT_TRUE(w.idle());
  ASSERT_EQ(done.size(), 20U);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(done[i], i);
}

TEST(mission_worker, AThrowingTaskDropsTheRestAndIsRethrownOnce) {
  std::vector<int> done;
  SerialWorker w(8);
  w.push([&] { done.push_back(1); });
  w.push([] { throw std::runtime_error("sprites missing"); });
  w.push([&] { done.push_back(3); });
  try {
    w.wait_idle();
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "sprites missing");
  }
  EXPECT_EQ(done, std::vector<int>{1});
  w.push([&] { done.push_back(4); });  // taken no more
  EXPECT_NO_THROW(w.wait_idle());      // once
  EXPECT_EQ(done, std::vector<int>{1});
}

TEST(mission_worker, CancelDropsTheQueueAndTheRunningTaskFinishes) {
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  std::promise<void> started;
  std::vector<int> done;
  {
    SerialWorker w(8);
    w.push([&, gate] {
      started.set_value();
      gate.wait();
      done.push_back(1);
    });
    for (int i = 2; i <= 5; ++i) w.push([&done, i] { done.push_back(i); });
    started.get_future().wait();
    w.cancel();
    EXPECT_FALSE(w.idle());  // the first still runs
    release.set_value();
    w.wait_idle();
    // The destructor joins (with a task queued it would drop it too).
  }
  EXPECT_EQ(done, std::vector<int>{1});
}

}  // namespace
}  // namespace flyloc::mission
