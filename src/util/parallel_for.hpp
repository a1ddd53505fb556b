// disstab::parallel_for: cv::parallel_for_ (docs/architecture.md, threads),
// with the ordering it guarantees made visible to ThreadSanitizer.
//
// Why a wrapper: OpenCV runs the stripes on its TBB workers, and Debian's
// TBB is not built with TSan, so TSan sees neither the hand-off of the
// caller's data to the workers nor the join at the end, and reports every
// read of a frame or parameter in a stripe as a race with the caller's
// writes before the call (scripts/run-tsan.sh, docs/reliability.md). In a
// TSan build the wrapper adds exactly those two edges; the stripes stay
// unordered among themselves, so a real race between stripes is still
// reported. In any other build it is cv::parallel_for_ itself.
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
