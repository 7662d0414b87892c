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
  // Calls fn(worker) once on each thread of the pool, worker 0 on the caller's. For per-thread state
  // that a thread should allocate itself: buffers that the main thread allocates one after another
  // share cache lines and pages at their seams, and two threads writing them slow each other down
  // (`bench rollouts` on sit_down, five runs alternating: 2 threads gave a median of 1.54x one
  // thread's rollouts/s with every SimData built on the main thread, 1.95x with each on its own).
  void forEachWorker(const std::function<void(int worker)>& fn);

 private:
  void workerLoop(int worker);
  void runItems(int worker);
  void runOnce(const std::function<void(int)>& fn, int worker);
  void keepFirstError();
  void finish();

  int size_;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int, int)>* fn_ = nullptr;
  const std::function<void(int)>* worker_fn_ = nullptr;
  int count_ = 0, next_ = 0, active_ = 0, remaining_ = 0;
  long generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

// One T per worker of the pool, each made by make() on the thread that will use it.
template <class Make>
auto perWorker(ThreadPool& pool, Make make) {
  std::vector<decltype(make())> out(pool.size());
  pool.forEachWorker([&](int w) { out[w] = make(); });
  return out;
}

}  // namespace simplan
