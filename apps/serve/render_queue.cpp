#include "render_queue.h"

#include "dasray/frame_memory.h"

#include <cstdio>
#include <exception>

namespace dasray::serve {

RenderQueue::RenderQueue(std::size_t prefault_bytes)
    : worker_([this, prefault_bytes] {
        if (prefault_bytes > 0) prefault_frame_memory(prefault_bytes);
        work();
      }) {}

RenderQueue::~RenderQueue() { stop(); }

void RenderQueue::submit(ClientId client, Task task) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    auto [it, inserted] = waiting_.try_emplace(client);
    if (!inserted) ++replaced_;
    it->second = std::move(task);
    if (running_ && running_client_ == client) cancel_running_.store(true);
  }
  wake_.notify_one();
}

void RenderQueue::forget(ClientId client) {
  std::lock_guard lock(mutex_);
  waiting_.erase(client);
  if (running_ && running_client_ == client) cancel_running_.store(true);
}

void RenderQueue::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    waiting_.clear();
    cancel_running_.store(true);
  }
  wake_.notify_one();
  if (worker_.joinable()) worker_.join();
}

std::size_t RenderQueue::waiting() const {
  std::lock_guard lock(mutex_);
  return waiting_.size();
}

void RenderQueue::work() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stopping_ || !waiting_.empty(); });
    if (stopping_) return;
    // Round-robin: the first client after the one served last, wrapping around.
    auto it = waiting_.upper_bound(last_served_);
    if (it == waiting_.end()) it = waiting_.begin();
    const ClientId client = it->first;
    Task task = std::move(it->second);
    waiting_.erase(it);
    last_served_ = running_client_ = client;
    running_ = true;
    cancel_running_.store(false);
    lock.unlock();
    try {
      task(cancel_running_);
    } catch (const std::exception& e) {  // a task reports its own errors; this is a last resort
      std::fprintf(stderr, "dasray serve: render task failed: %s\n", e.what());
    }
    task = nullptr;  // release what it holds (a session) outside the lock
    lock.lock();
    running_ = false;
  }
}

}  // namespace dasray::serve
