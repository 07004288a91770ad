#include "app/view/worker.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdio>
#include <exception>

namespace envlight::view {

Worker::Worker(std::function<void()> wake) : wake_(std::move(wake)), thread_([this] { run(); }) {}

Worker::~Worker() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
        jobs_.clear();
    }
    cv_.notify_all();
    thread_.join();
}

void Worker::post(std::function<void()> job) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        jobs_.push_back(std::move(job));
    }
    cv_.notify_one();
}

void Worker::toMain(std::function<void()> apply) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        results_.push_back(std::move(apply));
    }
    if (wake_) wake_();
}

int Worker::drain() {
    std::deque<std::function<void()>> ready;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        ready.swap(results_);
    }
    for (auto& f : ready) f();
    return int(ready.size());
}

bool Worker::busy() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return running_ || !jobs_.empty();
}

void Worker::run() {
    // Below the main thread (and lavapipe's rasteriser threads, which inherit the default):
    // a thumbnail or an irradiance number may wait a little, a frame should not. Linux applies
    // setpriority to the calling thread alone. Failure only costs responsiveness.
    (void)setpriority(PRIO_PROCESS, pid_t(syscall(SYS_gettid)), 5);
    for (;;) {
        std::function<void()> job;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            cv_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
            if (stop_) return;
            job = std::move(jobs_.front());
            jobs_.pop_front();
            running_ = true;
        }
        // Jobs report their own errors through toMain(); anything escaping is a bug, but must
        // not take the process down from a background thread.
        try {
            job();
        } catch (const std::exception& e) {
            std::fprintf(stderr, "envlight: view: background job failed: %s\n", e.what());
        }
        {
            std::lock_guard<std::mutex> lock(mutex_);
            running_ = false;
        }
        if (wake_) wake_();
    }
}

}  // namespace envlight::view
