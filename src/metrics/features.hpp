// Feature matching of disstab-metrics: keypoints and descriptors per frame
// (SIFT by default, ORB as the fast option) at a working resolution, spread
// over a grid, Lowe's ratio test, and RANSAC fits in full-resolution pixel
// coordinates: the dominant camera motion (a similarity with the largest
// spatial support) for the camera path, a homography for cropping and
// distortion.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

namespace disstab::metrics {

enum class Detector { Sift, Orb };

/// "sift" / "orb".
const char* detector_name(Detector d);
/// Parses "sift" or "orb" (case-insensitive); throws std::invalid_argument.
Detector parse_detector(const std::string& name);

struct FeatureOptions {
    Detector detector = Detector::Sift;
    int work_width = 640;     ///< frames wider than this are downscaled for detection
    int max_features = 1000;  ///< keypoints kept per frame (0: all, SIFT only)
    /// Keypoints are spread over a grid_cols x grid_rows grid of the frame:
    /// each cell first keeps its strongest max_features / cells keypoints,
    /// the rest of the budget goes to the strongest remaining ones. 1x1: the
    /// strongest overall (a textured object would take most of the budget).
    int grid_cols = 8, grid_rows = 6;
    double ratio = 0.7;              ///< Lowe ratio: best distance < ratio * second best
    double ransac_px = 5.0;          ///< homography RANSAC threshold (DIFRINT's), working pixels
    double motion_ransac_px = 2.0;   ///< camera-motion similarity RANSAC threshold, working pixels
    int motion_models = 4;           ///< candidate motions tried per pair (dominant one kept)
    int min_matches = 10;            ///< fewer ratio-test matches: no fit
    int min_inliers = 8;             ///< fewer RANSAC inliers: no fit
    bool mask_black_borders = true;  ///< no keypoints on or near flat black areas (warp borders)
};

/// Keypoints of one frame, in full-resolution pixel coordinates.
struct FrameFeatures {
    cv::Size size;       ///< full-resolution frame size
    double scale = 1.0;  ///< working resolution / full resolution
    std::vector<cv::Point2f> points;
    cv::Mat descriptors;  ///< one row per point
};

/// A fitted transform from one frame to another (full-resolution pixels).
struct Fit {
    bool ok = false;
    cv::Matx33d h = cv::Matx33d::eye();  ///< maps `from` coordinates to `to` coordinates
    int matches = 0;                     ///< ratio-test matches
    int inliers = 0;                     ///< RANSAC inliers
    int cells = 0;                       ///< grid cells holding an inlier (spatial support)
    int candidates = 0;                  ///< motion(): candidate motions found
    /// motion(): per grid cell, whether the chosen motion won it (empty when not ok)
    std::vector<char> cell_mask;
};

/// Why a fitted transform is no use: not finite, a non-positive determinant
/// of its affine part, a singular value of that part outside 0.2..5 (scale
/// 0.2..5 included), or, for a homography on a frame of `size`, a projective
/// part that puts the denominator w = h20 x + h21 y + 1 outside 0.5..2 at a
/// frame corner (the horizon line close to the frame: corner mappings blow
/// up, and the affine part no longer describes the frame). A 3x3 with
/// h(2,2) = 0 is unusable.
bool usable_transform(const cv::Matx33d& h, cv::Size size);

/// Whether an inter-frame camera motion (a similarity from motion()) is
/// physically plausible between consecutive frames of `size`: scale
/// 0.5..2, rotation below 45 degrees, the frame centre moved by less than
/// the frame diagonal.
bool plausible_motion(const cv::Matx33d& s, cv::Size size);

class FeatureMatcher {
public:
    explicit FeatureMatcher(const FeatureOptions& options = {});

    const FeatureOptions& options() const { return options_; }

    /// Keypoints and descriptors of a frame (any type to_grey() accepts).
    FrameFeatures detect(const cv::Mat& frame) const;

    /// Homography (8 DOF) by RANSAC (options().ransac_px) from matches of
    /// `from` to `to`; not ok when !usable_transform().
    Fit homography(const FrameFeatures& from, const FrameFeatures& to) const;

    /// Similarity (rotation, uniform scale, translation; 4 DOF) by RANSAC
    /// (options().ransac_px).
    Fit similarity(const FrameFeatures& from, const FrameFeatures& to) const;

    /// The dominant camera motion from `from` to `to`, a similarity. Up to
    /// options().motion_models candidate similarities are fitted by RANSAC
    /// (options().motion_ransac_px), each on the matches the previous ones
    /// left out. Each match is assigned to the candidate with the smallest
    /// residual (within the threshold), and each grid cell to the candidate
    /// with most matches in it. The candidate that wins most cells is the
    /// camera; a cell that `previous_cells` (the previous pair's
    /// Fit::cell_mask) also gave to the camera counts 1.5. The majority by
    /// area and persistent in time, not by keypoint count: a textured
    /// moving object can hold most keypoints, but the background covers
    /// most of the frame and stays where it is. The winner is refitted by
    /// least squares on its matches in the cells it won, dropping residuals
    /// beyond 3 robust sigmas. Not ok with fewer than options().min_inliers
    /// inliers or when !plausible_motion().
    Fit motion(const FrameFeatures& from, const FrameFeatures& to,
               const std::vector<char>* previous_cells = nullptr) const;

    /// The grid cell (0 .. grid_cols*grid_rows-1) of a full-resolution point.
    int cell_of(const cv::Point2f& p, cv::Size size) const;

private:
    void match(const FrameFeatures& from, const FrameFeatures& to, std::vector<cv::Point2f>& src,
               std::vector<cv::Point2f>& dst) const;

    FeatureOptions options_;
    cv::Ptr<cv::Feature2D> detector_;
    cv::Ptr<cv::DescriptorMatcher> matcher_;
};

}  // namespace disstab::metrics
