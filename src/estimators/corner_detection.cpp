#include "estimators/corner_detection.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace disstab {

void structure_tensor(const cv::Mat& gx, const cv::Mat& gy, const TensorWindow& window,
                      StructureTensor& out) {
    cv::multiply(gx, gx, out.jxx);
    cv::multiply(gy, gy, out.jyy);
    cv::multiply(gx, gy, out.jxy);
    for (cv::Mat* m : {&out.jxx, &out.jyy, &out.jxy}) {
        if (window.kind == TensorWindow::Kind::Gaussian) {
            cv::GaussianBlur(*m, *m, cv::Size(0, 0), window.size);
        } else {
            const int side = int(window.size);
            cv::boxFilter(*m, *m, CV_32F, cv::Size(side, side));
        }
    }
}

void local_maxima(const cv::Mat& response, int border_px, float min_response, cv::Mat& dilated,
                  std::vector<CornerCandidate>& out) {
    CV_Assert(response.type() == CV_32FC1);
    cv::dilate(response, dilated, cv::Mat());
    out.clear();
    for (int y = border_px; y < response.rows - border_px; ++y) {
        const float *r = response.ptr<float>(y), *d = dilated.ptr<float>(y);
        for (int x = border_px; x < response.cols - border_px; ++x)
            if (r[x] >= min_response && r[x] == d[x]) out.push_back({r[x], {x, y}});
    }
    std::sort(out.begin(), out.end(), [](const CornerCandidate& a, const CornerCandidate& b) {
        if (a.response != b.response) return a.response > b.response;
        return a.position.y != b.position.y ? a.position.y < b.position.y
                                            : a.position.x < b.position.x;
    });
}

void thin_by_distance(const std::vector<CornerCandidate>& candidates, cv::Size size,
                      int min_distance_px, int max_corners, std::vector<cv::Point>& out) {
    out.clear();
    const int d = std::max(1, min_distance_px);
    const int gw = size.width / d + 1, gh = size.height / d + 1;
    std::vector<std::vector<cv::Point>> grid(std::size_t(gw) * gh);
    for (const CornerCandidate& c : candidates) {
        if (int(out.size()) >= max_corners) break;
        const cv::Point p = c.position;
        const int cx = p.x / d, cy = p.y / d;
        bool free = true;
        for (int y = std::max(0, cy - 1); free && y <= std::min(gh - 1, cy + 1); ++y)
            for (int x = std::max(0, cx - 1); free && x <= std::min(gw - 1, cx + 1); ++x)
                for (const cv::Point& q : grid[std::size_t(y) * gw + x])
                    if ((q - p).dot(q - p) < d * d) {
                        free = false;
                        break;
                    }
        if (!free) continue;
        grid[std::size_t(cy) * gw + cx].push_back(p);
        out.push_back(p);
    }
}

}  // namespace disstab
