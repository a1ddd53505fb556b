#include "frame/noise_level.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace disstab {

// The kernel [1 -2 1; -2 4 -2; 1 -2 1] summed directly in integers, row by
// row: no float copy of the frame, and the same figure on every machine.
double noise_sigma_grey(const cv::Mat& grey) {
    CV_Assert(grey.type() == CV_8UC1);
    if (grey.cols < 3 || grey.rows < 3) return 0.0;
    std::int64_t sum = 0;
    for (int y = 1; y < grey.rows - 1; ++y) {
        const uchar* u = grey.ptr<uchar>(y - 1);
        const uchar* r = grey.ptr<uchar>(y);
        const uchar* d = grey.ptr<uchar>(y + 1);
        for (int x = 1; x < grey.cols - 1; ++x) {
            const int v = (u[x - 1] + u[x + 1] + d[x - 1] + d[x + 1]) -
                          2 * (u[x] + d[x] + r[x - 1] + r[x + 1]) + 4 * r[x];
            sum += std::abs(v);
        }
    }
    const double n = double(grey.cols - 2) * double(grey.rows - 2);
    // E|v| = sigma * sqrt(2 / pi) * sqrt(36) for white Gaussian noise.
    return std::sqrt(M_PI / 2.0) * double(sum) / (6.0 * n);
}

}  // namespace disstab
