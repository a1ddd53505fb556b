// The threads of one stabilizer: its parallel loops (disstab::parallel_for)
// run on the calling thread plus the pool's own workers, never on a
// process-wide pool whose size other users could change (docs/architecture.md,
// threads).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include <opencv2/core/utility.hpp>

namespace disstab {

class WorkerPool {
public:
    /// `threads` in all, the caller included (threads - 1 workers); 0: one
    /// per core (std::thread::hardware_concurrency()).
    explicit WorkerPool(int threads);
    ~WorkerPool();
    WorkerPool(const WorkerPool&) = delete;
    WorkerPool& operator=(const WorkerPool&) = delete;

    int threads() const { return int(workers_.size()) + 1; }

    /// body over `range` cut into stripes as cv::parallel_for_ cuts it
    /// (nstripes <= 0: one per index), taken by the caller and the workers;
    /// returns when every stripe is done, rethrowing the first exception a
    /// stripe threw. A body called this way that calls parallel_for again
    /// runs that loop on its own thread.
    void run(const cv::Range& range, const cv::ParallelLoopBody& body, double nstripes);

private:
    struct Job;
    void work();
    static void take_stripes(Job& job);

    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    Job* job_ = nullptr;
    std::uint64_t generation_ = 0;
    int busy_ = 0;
    bool stop_ = false;
};

/// Makes `pool` the one disstab::parallel_for uses on this thread for the
/// scope (nullptr: run loops on this thread alone); the previous one is put
/// back. Thread-local, so two stabilizers on two streaming threads never
/// see each other's.
class ScopedWorkerPool {
public:
    explicit ScopedWorkerPool(WorkerPool* pool);
    ~ScopedWorkerPool();
    ScopedWorkerPool(const ScopedWorkerPool&) = delete;
    ScopedWorkerPool& operator=(const ScopedWorkerPool&) = delete;

    /// The pool of this thread's innermost scope, or nullptr.
    static WorkerPool* current();

private:
    WorkerPool* saved_;
};

}  // namespace disstab
