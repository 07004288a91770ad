// One background thread for the viewer's slow work (loading a map, its SAT, the irradiance
// reference, a partition of 1024 lights, thumbnails), so the window never stalls on it. Jobs run
// in order; a job hands its result back with toMain(), and the main loop applies those results
// in drain(), on the thread that owns the Vulkan and ImGui state. Nothing here touches Vulkan.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>

namespace envlight::view {

class Worker {
public:
    // wake() is called (from the worker) after each toMain(), e.g. glfwPostEmptyEvent, so a
    // main loop blocked in glfwWaitEvents sees the result at once.
    explicit Worker(std::function<void()> wake);
    // Drops queued jobs, waits for the running one, joins.
    ~Worker();
    Worker(const Worker&) = delete;
    Worker& operator=(const Worker&) = delete;

    void post(std::function<void()> job);
    void toMain(std::function<void()> apply);  // callable from jobs
    // Main thread: runs the results handed back so far, in order. Returns how many ran.
    int drain();
    // A job is queued or running (the "loading..." state of the panel).
    bool busy() const;

private:
    void run();
    std::function<void()> wake_;
    mutable std::mutex mutex_;
    std::condition_variable cv_;
    std::deque<std::function<void()>> jobs_;
    std::deque<std::function<void()>> results_;
    bool running_ = false;  // a job is executing
    bool stop_ = false;
    std::thread thread_;
};

}  // namespace envlight::view
