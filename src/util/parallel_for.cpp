#include "util/parallel_for.hpp"

#include "util/sanitizers.hpp"

#ifdef DISSTAB_TSAN
#include <sanitizer/tsan_interface.h>
#endif

namespace disstab {

#ifdef DISSTAB_TSAN
namespace {

// Each stripe starts after everything the caller did before the call, and
// the caller continues after everything every stripe did. A stripe
// acquires on the body's own address (`this` arrives in a register, so
// nothing is read before the acquire) and releases on `done`.
class OrderedStripes final : public cv::ParallelLoopBody {
public:
    OrderedStripes(const cv::ParallelLoopBody& body, void* done) : body_(body), done_(done) {}
    void operator()(const cv::Range& range) const override {
        __tsan_acquire(const_cast<OrderedStripes*>(this));
        body_(range);
        __tsan_release(done_);
    }

private:
    const cv::ParallelLoopBody& body_;
    void* done_;
};

}  // namespace

void parallel_for(const cv::Range& range, const cv::ParallelLoopBody& body, double nstripes) {
    char done = 0;  // an address for TSan's clock, private to this call
    OrderedStripes stripes(body, &done);
    __tsan_release(&stripes);
    cv::parallel_for_(range, stripes, nstripes);
    __tsan_acquire(&done);
}
#else
void parallel_for(const cv::Range& range, const cv::ParallelLoopBody& body, double nstripes) {
    cv::parallel_for_(range, body, nstripes);
}
#endif

}  // namespace disstab
