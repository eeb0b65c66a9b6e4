#include "flyloc/mission/worker.hpp"

#include <utility>

#include "flyloc/core/check.hpp"

namespace flyloc::mission {

SerialWorker::SerialWorker(std::size_t capacity) : capacity_(capacity) {
  FLYLOC_CHECK(capacity >= 1, "SerialWorker: capacity must be >= 1");
  thread_ = std::thread([this] { run(); });
}

SerialWorker::~SerialWorker() {
  {
    std::lock_guard lock(mutex_);
    stopped_ = true;
    quit_ = true;
    queue_.clear();
  }
  changed_.notify_all();
  thread_.join();
}

void SerialWorker::push(std::function<void()> task) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return stopped_ || queue_.size() < capacity_; });
  if (stopped_) return;
  queue_.push_back(std::move(task));
  changed_.notify_all();
}

bool SerialWorker::idle() const {
  std::lock_guard lock(mutex_);
  return queue_.empty() && !running_;
}

void SerialWorker::wait_idle() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return queue_.empty() && !running_; });
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void SerialWorker::cancel() {
  {
    std::lock_guard lock(mutex_);
    stopped_ = true;
    queue_.clear();
  }
  changed_.notify_all();
}

void SerialWorker::run() {
  std::unique_lock lock(mutex_);
  while (true) {
    changed_.wait(lock, [&] { return quit_ || !queue_.empty(); });
    if (queue_.empty()) return;  // quit_, nothing left
    std::function<void()> task = std::move(queue_.front());
    queue_.pop_front();
    running_ = true;
    lock.unlock();
    std::exception_ptr error;
    try {
      task();
    } catch (...) {
      error = std::current_exception();
    }
    task = nullptr;  // its captures go before the worker reports idle
    lock.lock();
    running_ = false;
    if (error) {
      if (!error_) error_ = error;
      stopped_ = true;
      queue_.clear();
    }
    changed_.notify_all();
  }
}

}  // namespace flyloc::mission
