#include "util/parallel_for.hpp"

#include "util/worker_pool.hpp"

namespace disstab {

void parallel_for(const cv::Range& range, const cv::ParallelLoopBody& body, double nstripes) {
    if (range.empty()) return;
    if (WorkerPool* pool = ScopedWorkerPool::current())
        pool->run(range, body, nstripes);
    else
        body(range);
}

}  // namespace disstab
