#include "metrics/image.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace disstab::metrics {

double black_border_fraction(const cv::Mat& grey, int level) {
    if (grey.empty()) return 0.0;
    cv::Mat black = grey <= level;
    cv::morphologyEx(black, black, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
    if (cv::countNonZero(black) == 0) return 0.0;
    cv::Mat labels;
    const int n = cv::connectedComponents(black, labels, 8, CV_32S);
    std::vector<char> touches(std::size_t(n), 0);
    const int w = labels.cols, h = labels.rows;
    for (int x = 0; x < w; ++x) {
        touches[std::size_t(labels.at<int>(0, x))] = 1;
        touches[std::size_t(labels.at<int>(h - 1, x))] = 1;
    }
    for (int y = 0; y < h; ++y) {
        touches[std::size_t(labels.at<int>(y, 0))] = 1;
        touches[std::size_t(labels.at<int>(y, w - 1))] = 1;
    }
    touches[0] = 0;  // label 0: not black
    long count = 0;
    for (int y = 0; y < h; ++y) {
        const int* row = labels.ptr<int>(y);
        for (int x = 0; x < w; ++x) count += touches[std::size_t(row[x])];
    }
    return double(count) / (double(w) * h);
}

cv::Mat to_grey(const cv::Mat& frame) {
    if (frame.empty()) return {};
    cv::Mat eight = frame;
    if (frame.depth() != CV_8U) {
        double scale = 1.0;
        switch (frame.depth()) {
            case CV_16U:
                scale = 255.0 / 65535.0;
                break;
            case CV_16S:
                scale = 255.0 / 32767.0;
                break;
            case CV_32F:
            case CV_64F:
                scale = 255.0;
                break;  // floats in 0..1
            default:
                break;
        }
        frame.convertTo(eight, CV_MAKETYPE(CV_8U, frame.channels()), scale);
    }
    switch (eight.channels()) {
        case 1:
            return eight;
        case 3: {
            cv::Mat g;
            cv::cvtColor(eight, g, cv::COLOR_BGR2GRAY);
            return g;
        }
        case 4: {
            cv::Mat g;
            cv::cvtColor(eight, g, cv::COLOR_BGRA2GRAY);
            return g;
        }
        default:
            throw std::invalid_argument("to_grey: unsupported number of channels");
    }
}

cv::Rect centre_rect(cv::Size size, double fraction) {
    fraction = std::clamp(fraction, 1e-3, 1.0);
    const int w = std::max(1, int(std::lround(size.width * fraction)));
    const int h = std::max(1, int(std::lround(size.height * fraction)));
    return {(size.width - w) / 2, (size.height - h) / 2, w, h};
}

double psnr_db(const cv::Mat& a, const cv::Mat& b, double centre_fraction, double cap_db) {
    if (a.size() != b.size()) throw std::invalid_argument("psnr_db: frames differ in size");
    const cv::Rect r = centre_rect(a.size(), centre_fraction);
    const cv::Mat ga = to_grey(a)(r), gb = to_grey(b)(r);
    const double mse = cv::norm(ga, gb, cv::NORM_L2SQR) / double(r.area());
    if (mse <= 0.0) return cap_db;
    return std::min(cap_db, 10.0 * std::log10(255.0 * 255.0 / mse));
}

std::optional<double> itf_db(const std::vector<cv::Mat>& frames, double centre_fraction,
                             double cap_db) {
    if (frames.size() < 2) return std::nullopt;
    double sum = 0.0;
    for (std::size_t i = 1; i < frames.size(); ++i)
        sum += psnr_db(frames[i - 1], frames[i], centre_fraction, cap_db);
    return sum / double(frames.size() - 1);
}

}  // namespace disstab::metrics
