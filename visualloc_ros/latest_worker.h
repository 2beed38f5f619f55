// A worker thread that processes only the newest item: submit() replaces an
// item the worker has not started on (the replaced one is dropped and
// counted), so a slow consumer never builds a backlog. At most two items are
// alive at a time: the one being processed and the newest waiting one.
// Each dropped item is handed to `drop` (the node withdraws its ticket from
// the core), outside the lock.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

namespace visualloc_ros {

template <typename T>
class LatestWorker {
 public:
  using Process = std::function<void(const T&)>;

  explicit LatestWorker(Process process, Process drop = nullptr)
      : process_(std::move(process)), drop_(std::move(drop)), thread_([this] { run(); }) {}
  ~LatestWorker() { stop(); }
  LatestWorker(const LatestWorker&) = delete;
  LatestWorker& operator=(const LatestWorker&) = delete;

  // Returns true if a waiting item was replaced (dropped).
  bool submit(T item) {
    std::optional<T> replaced;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (stopping_) {
        lock.unlock();
        if (drop_) drop_(item);
        return false;
      }
      replaced.swap(pending_);
      pending_ = std::move(item);
    }
    cv_.notify_one();
    if (replaced && drop_) drop_(*replaced);
    return replaced.has_value();
  }

  // Finishes the item in progress, drops the waiting one, joins the thread.
  void stop() {
    std::optional<T> dropped;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_ && !thread_.joinable()) return;
      stopping_ = true;
      dropped.swap(pending_);
    }
    cv_.notify_one();
    if (thread_.joinable()) thread_.join();
    if (dropped && drop_) drop_(*dropped);
  }

 private:
  void run() {
    for (;;) {
      T item;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] { return stopping_ || pending_.has_value(); });
        if (stopping_) return;
        item = std::move(*pending_);
        pending_.reset();
      }
      process_(item);
    }
  }

  Process process_, drop_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<T> pending_;
  bool stopping_ = false;
  std::thread thread_;  // last: started after the other members exist
};

}  // namespace visualloc_ros
