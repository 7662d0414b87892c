#include "simplan/thread_pool.hpp"

namespace simplan {

ThreadPool::ThreadPool(int threads) {
  size_ = threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
  for (int w = 1; w < size_; ++w) threads_.emplace_back([this, w] { workerLoop(w); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : threads_) t.join();
}

void ThreadPool::runItems(int worker) {
  for (;;) {
    int i;
    {
      std::lock_guard lock(mutex_);
      if (next_ >= count_ || error_) return;
      i = next_++;
    }
    try {
      (*fn_)(i, worker);
    } catch (...) {
      keepFirstError();
    }
  }
}

void ThreadPool::runOnce(const std::function<void(int)>& fn, int worker) {
  try {
    fn(worker);
  } catch (...) {
    keepFirstError();
  }
}

// Called inside a catch block.
void ThreadPool::keepFirstError() {
  std::lock_guard lock(mutex_);
  if (!error_) error_ = std::current_exception();
}

void ThreadPool::workerLoop(int worker) {
  long seen = 0;
  for (;;) {
    const std::function<void(int)>* once;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      // The generation and its kind are read together, so a worker that wakes late never runs a
      // forEachWorker call twice or an old one at all.
      seen = generation_;
      once = worker_fn_;
      ++active_;
    }
    if (once)
      runOnce(*once, worker);
    else
      runItems(worker);
    {
      std::lock_guard lock(mutex_);
      --active_;
      if (once) --remaining_;
    }
    done_.notify_all();
  }
}

void ThreadPool::parallelFor(int count, const std::function<void(int, int)>& fn) {
  {
    std::lock_guard lock(mutex_);
    fn_ = &fn;
    worker_fn_ = nullptr;
    count_ = count;
    next_ = 0;
    error_ = nullptr;
    ++generation_;
  }
  wake_.notify_all();
  runItems(0);
  finish();
}

void ThreadPool::forEachWorker(const std::function<void(int)>& fn) {
  {
    std::lock_guard lock(mutex_);
    worker_fn_ = &fn;
    fn_ = nullptr;
    remaining_ = size_ - 1;
    error_ = nullptr;
    ++generation_;
  }
  wake_.notify_all();
  runOnce(fn, 0);
  finish();
}

void ThreadPool::finish() {
  std::exception_ptr error;
  {
    std::unique_lock lock(mutex_);
    // Every item has been taken (or every worker has to run once); wait for the workers still busy.
    done_.wait(lock, [&] { return active_ == 0 && remaining_ == 0; });
    fn_ = nullptr;
    worker_fn_ = nullptr;
    error = error_;
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace simplan
