// A Gaussian low-pass over a DFT spectrum: the weights phase correlation
// puts on the normalised cross-power spectrum, so its peak is a Gaussian of
// 1 / (2 pi sigma) px that a Gaussian fit locates (method=phase,
// src/estimators/phase_correlation_estimator.cpp; the border ring's check,
// src/trust/border_probe.cpp).
#pragma once

#include <opencv2/core.hpp>

namespace disstab {

/// CV_32F weights of a dft_size spectrum in DFT layout (negative
/// frequencies at the end): exp(-|f|^2 / 2 sigma^2), f in cycles/px.
/// sigma <= 0: all ones (no low-pass).
cv::Mat gaussian_spectrum_lowpass(cv::Size dft_size, double sigma_cycles_px);

}  // namespace disstab
