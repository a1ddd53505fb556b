// disstab::parallel_for: the parallel loop of disstab's own code (the
// estimators' block and tile loops, the warp, the analysis downscale).
//
// It runs on the WorkerPool of the calling thread's ScopedWorkerPool (the
// Stabilizer sets its own around push() and render()), or on the calling
// thread alone when there is none: never on OpenCV's process-wide pool,
// whose size is the application's (docs/architecture.md, threads). Bodies
// must give the same result for any split of the range, which is what keeps
// the output independent of the thread count.
#pragma once

#include <functional>

#include <opencv2/core/utility.hpp>

namespace disstab {

void parallel_for(const cv::Range& range, const cv::ParallelLoopBody& body, double nstripes = -1.);

inline void parallel_for(const cv::Range& range, std::function<void(const cv::Range&)> stripe,
                         double nstripes = -1.) {
    parallel_for(range, cv::ParallelLoopBodyLambdaWrapper(std::move(stripe)), nstripes);
}

}  // namespace disstab
