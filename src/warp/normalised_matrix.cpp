#include "warp/normalised_matrix.hpp"

#include <cmath>

namespace disstab {

// In pixels q - c = z (R (p - c) + t). With x_n - 0.5 = (x - c.x) / W and
// y_n - 0.5 = -(y - c.y) / H (y flips):
//   x'_n - 0.5 = z ( cos (x_n - 0.5) + sin H/W (y_n - 0.5) + t.x / W)
//   y'_n - 0.5 = z (-sin W/H (x_n - 0.5) + cos (y_n - 0.5) - t.y / H)
std::array<double, 16> normalised_matrix(const ZoomedTransform& t, cv::Size size) {
    const double w = size.width, h = size.height, z = t.zoom;
    const double cs = std::cos(t.rigid.angle_rad), sn = std::sin(t.rigid.angle_rad);
    const double a00 = z * cs, a01 = z * sn * h / w;
    const double a10 = -z * sn * w / h, a11 = z * cs;
    const double b0 = 0.5 - 0.5 * (a00 + a01) + z * t.rigid.dx_px / w;
    const double b1 = 0.5 - 0.5 * (a10 + a11) - z * t.rigid.dy_px / h;
    return {a00, a10, 0, 0,  //
            a01, a11, 0, 0,  //
            0,   0,   1, 0,  //
            b0,  b1,  0, 1};
}

}  // namespace disstab
