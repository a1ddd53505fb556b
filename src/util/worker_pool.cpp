#include "util/worker_pool.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>

namespace disstab {

namespace {

thread_local WorkerPool* current_pool = nullptr;

}  // namespace

struct WorkerPool::Job {
    const cv::ParallelLoopBody* body = nullptr;
    cv::Range range;
    int nstripes = 1;
    std::atomic<int> next{0};
    std::mutex error_mutex;
    std::exception_ptr error;
};

WorkerPool::WorkerPool(int threads) {
    if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
    workers_.reserve(std::size_t(threads - 1));
    for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { work(); });
}

WorkerPool::~WorkerPool() {
    {
        const std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
}

// Stripe s of n covers [start + s len / n, start + (s + 1) len / n), rounded
// as cv::parallel_for_ rounds; the last one ends at range.end.
void WorkerPool::take_stripes(Job& job) {
    const ScopedWorkerPool serial(nullptr);  // a nested loop runs on this thread
    const std::int64_t len = job.range.end - job.range.start;
    const int n = job.nstripes;
    for (int s = job.next.fetch_add(1); s < n; s = job.next.fetch_add(1)) {
        const int start = int(job.range.start + (std::int64_t(s) * len + n / 2) / n);
        const int end = s + 1 >= n ? job.range.end
                                   : int(job.range.start + (std::int64_t(s + 1) * len + n / 2) / n);
        try {
            (*job.body)(cv::Range(start, end));
        } catch (...) {
            const std::lock_guard<std::mutex> lock(job.error_mutex);
            if (!job.error) job.error = std::current_exception();
        }
    }
}

void WorkerPool::run(const cv::Range& range, const cv::ParallelLoopBody& body, double nstripes) {
    if (range.empty()) return;
    const double len = range.end - range.start;
    const int n = int(std::lround(nstripes <= 0 ? len : std::min(std::max(nstripes, 1.0), len)));
    if (workers_.empty() || n <= 1) {
        const ScopedWorkerPool serial(nullptr);
        body(range);
        return;
    }
    Job job;
    job.body = &body;
    job.range = range;
    job.nstripes = n;
    {
        const std::lock_guard<std::mutex> lock(mutex_);
        job_ = &job;
        ++generation_;
        busy_ = int(workers_.size());
    }
    wake_.notify_all();
    take_stripes(job);
    {
        // Every worker has left the job before it goes out of scope.
        std::unique_lock<std::mutex> lock(mutex_);
        done_.wait(lock, [this] { return busy_ == 0; });
        job_ = nullptr;
    }
    if (job.error) std::rethrow_exception(job.error);
}

void WorkerPool::work() {
    // Not generation_ as this thread first sees it: a job may already have
    // been posted by then, and it waits for this worker too.
    std::uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
        Job* job = job_;
        lock.unlock();
        take_stripes(*job);
        lock.lock();
        if (--busy_ == 0) done_.notify_one();
    }
}

ScopedWorkerPool::ScopedWorkerPool(WorkerPool* pool) : saved_(current_pool) {
    current_pool = pool;
}

ScopedWorkerPool::~ScopedWorkerPool() {
    current_pool = saved_;
}

WorkerPool* ScopedWorkerPool::current() {
    return current_pool;
}

}  // namespace disstab
