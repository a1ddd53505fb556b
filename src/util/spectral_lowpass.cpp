#include "util/spectral_lowpass.hpp"

#include <cmath>

namespace disstab {

cv::Mat gaussian_spectrum_lowpass(cv::Size dft_size, double sigma) {
    cv::Mat weights(dft_size, CV_32F);
    const int W = dft_size.width, H = dft_size.height;
    for (int y = 0; y < H; ++y) {
        const double fy = double(y <= H / 2 ? y : y - H) / H;
        float* row = weights.ptr<float>(y);
        for (int x = 0; x < W; ++x) {
            const double fx = double(x <= W / 2 ? x : x - W) / W;
            row[x] = sigma > 0 ? float(std::exp(-(fx * fx + fy * fy) / (2 * sigma * sigma))) : 1.0f;
        }
    }
    return weights;
}

}  // namespace disstab
