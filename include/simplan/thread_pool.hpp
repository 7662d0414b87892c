#pragma once
// A fixed set of worker threads that run an indexed loop together. The caller's thread works too, so
// ThreadPool(1) runs everything inline. Work items are taken in chunks of one from a shared counter:
// rollouts differ a lot in length (early termination), so static partitioning would idle threads.
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace simplan {

class ThreadPool {
 public:
  // threads <= 0: one per hardware thread.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return size_; }
  // Calls fn(index, worker) for every index in [0, count), worker in [0, size()). Returns when all are
  // done; the first exception thrown by fn is rethrown here (the remaining items are skipped).
  void parallelFor(int count, const std::function<void(int index, int worker)>& fn);

 private:
  void workerLoop(int worker);
  void runItems(int worker);

  int size_;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int, int)>* fn_ = nullptr;
  int count_ = 0, next_ = 0, active_ = 0;
  long generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace simplan
