// Interface of the frame compensator: apply a correction to one image plane.
#pragma once

#include <opencv2/core.hpp>

#include "disstab/plane_format.hpp"
#include "disstab/rigid_transform.hpp"

namespace disstab {

/// What a pixel whose source lies outside the frame gets.
enum class EdgeMode {
    Constant,   ///< the plane's border colour
    Replicate,  ///< the nearest edge pixel (cv::BORDER_REPLICATE)
    Reflect,    ///< mirrored about the edge pixel (cv::BORDER_REFLECT_101)
};

/// One warp: the rigid correction, then a zoom about the frame centre
/// (ZoomedTransform), and how the outside of the frame is extrapolated.
struct WarpRequest {
    ZoomedTransform transform;
    EdgeMode edge = EdgeMode::Constant;
};

class Compensator {
public:
    virtual ~Compensator() = default;

    /// Warp src into dst (same size and type, distinct buffers) so that a
    /// point p of the full-resolution input frame lands at
    /// apply(warp.transform, p, frame_centre(full_size)). Pixels whose source
    /// lies outside the frame get `border` (per channel) with
    /// EdgeMode::Constant, edge pixels otherwise.
    virtual void warp(const cv::Mat& src, cv::Mat& dst, const WarpRequest& warp, cv::Size full_size,
                      PlaneGeometry geometry, const cv::Scalar& border) const = 0;

    /// The rigid correction alone, constant border.
    void warp_plane(const cv::Mat& src, cv::Mat& dst, const RigidTransform& correction,
                    cv::Size full_size, PlaneGeometry geometry, const cv::Scalar& border) const {
        warp(src, dst, WarpRequest{{correction, 1.0}, EdgeMode::Constant}, full_size, geometry,
             border);
    }
};

/// The 2x3 matrix mapping plane coordinates of the output to plane
/// coordinates of the input for this correction (what cv::warpAffine wants
/// with WARP_INVERSE_MAP).
cv::Matx23d plane_inverse_map(const RigidTransform& correction, cv::Size full_size,
                              PlaneGeometry geometry);
cv::Matx23d plane_inverse_map(const ZoomedTransform& correction, cv::Size full_size,
                              PlaneGeometry geometry);

/// CV_8UC1 mask of the plane's output pixels that have a source in the
/// input (255) and those that have none (0): the source point, rounded to
/// the nearest pixel, falls outside the plane.
void coverage_mask(const ZoomedTransform& correction, cv::Size full_size, PlaneGeometry geometry,
                   cv::Size plane_size, cv::Mat& mask);

}  // namespace disstab
