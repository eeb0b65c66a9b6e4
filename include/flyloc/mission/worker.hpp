#pragma once
/// One worker thread that runs tasks in the order they were pushed (docs/mission.md, "The
/// simulated camera"): the mission loop hands each frame's rendering and detection to it, so a
/// real-time vehicle keeps getting its setpoints while the pixels are worked on.
///
/// The queue is bounded: push() waits while `capacity` tasks are queued. A task that throws ends
/// the work: the tasks after it are dropped, and wait_idle() rethrows its exception on the
/// caller's thread. The destructor cancels what is queued and joins the thread (the running task
/// finishes first), so every exit path of the caller, exceptions included, joins it.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace flyloc::mission {

class SerialWorker {
 public:
  /// Requires capacity >= 1 (aborts otherwise).
  explicit SerialWorker(std::size_t capacity);
  ~SerialWorker();
  SerialWorker(const SerialWorker&) = delete;
  SerialWorker& operator=(const SerialWorker&) = delete;

  /// Queues a task; waits while the queue is full. After a task threw or after cancel(), the
  /// task is dropped.
  void push(std::function<void()> task);
  /// True when nothing is queued and no task runs (also after a failure or cancel()).
  [[nodiscard]] bool idle() const;
  /// Waits until idle(); then rethrows the first exception a task threw (once).
  void wait_idle();
  /// Drops the queued tasks and takes no more; the running one finishes. Does not wait.
  void cancel();

 private:
  void run();

  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::function<void()>> queue_;
  bool running_ = false;  // a task is being run
  bool stopped_ = false;  // cancel() or a task threw: no more tasks
  bool quit_ = false;     // the destructor: the thread ends
  std::exception_ptr error_;
  std::thread thread_;  // last: started once the rest is set up
};

}  // namespace flyloc::mission
