// The compensator: one bilinear affine warp per plane (cv::warpAffine).
#pragma once

#include "disstab/compensator.hpp"

namespace disstab {

/// Bilinear warp of an 8-bit plane (1-4 channels) by a pure translation:
/// dst(x, y) = src(x + tx, y + ty), bit-identical to cv::warpAffine with
/// WARP_INVERSE_MAP and the same border mode, several times cheaper. The
/// warp uses this path whenever the plane's map has no rotation or zoom.
void translate_plane(const cv::Mat& src, cv::Mat& dst, double tx, double ty, int border_mode,
                     const cv::Scalar& border);

/// Bilinear warp of a one-channel 8-bit plane by an affine map from output
/// to input coordinates (what cv::warpAffine takes with WARP_INVERSE_MAP),
/// bit-identical to cv::warpAffine with the same border mode, about three
/// times cheaper (AVX2, eight pixels at a time).
void warp_affine_c1(const cv::Mat& src, cv::Mat& dst, const cv::Matx23d& map, int border_mode,
                    const cv::Scalar& border);

/// The same warp for a region of the output only: dst gets the pixels
/// (origin.x .. origin.x + dst.cols - 1, origin.y .. origin.y + dst.rows - 1)
/// of the whole output, bit for bit, at the cost of the region's pixels
/// (the border check of src/trust/border_probe.hpp warps its ring only).
void warp_affine_c1(const cv::Mat& src, cv::Mat& dst, const cv::Matx23d& map, cv::Point origin,
                    int border_mode, const cv::Scalar& border);

/// Which pixels of that region have a source pixel: 255 where
/// cv::warpAffine(INTER_NEAREST | WARP_INVERSE_MAP, BORDER_CONSTANT) of an
/// all-255 plane of src_size gives 255, 0 where it gives the border.
void coverage_c1(cv::Size src_size, cv::Mat& dst, const cv::Matx23d& map, cv::Point origin);

/// True when coverage_c1 would give 255 at every pixel of `region` (output
/// coordinates): its four corners map at least 0.01 px inside the source,
/// which the fixed-point rounding (under 1/1024 px) cannot undo; false
/// says nothing (then coverage_c1 tells). Four points instead of a pass
/// over the region.
bool covers_region(cv::Size src_size, const cv::Matx23d& map, const cv::Rect& region);

/// dst = src shrunk by an integer factor k >= 3 (src exactly k x size),
/// bit-identical to cv::resize(INTER_AREA), whose scalar path it replaces
/// (about 5x fewer instructions at 1920x1080 -> 480x270). Returns false
/// (dst untouched) for other sizes and types: use cv::resize then.
bool area_downscale(const cv::Mat& src, cv::Mat& dst, cv::Size size);

class AffineCompensator final : public Compensator {
public:
    void warp(const cv::Mat& src, cv::Mat& dst, const WarpRequest& warp, cv::Size full_size,
              PlaneGeometry geometry, const cv::Scalar& border) const override;
};

}  // namespace disstab
