#include "disstab/rigid_transform.hpp"

#include <cmath>

namespace disstab {

// With both transforms about the same centre c, write q = R_a (p - c) + c + t_a.
// Then b(q) - c = R_b (R_a (p - c) + t_a) + t_b, so the composition is a
// rotation by (a_b + a_a) about c followed by R_b t_a + t_b.
RigidTransform compose(const RigidTransform& b, const RigidTransform& a) {
    const double cb = std::cos(b.angle_rad), sb = std::sin(b.angle_rad);
    return {cb * a.dx_px - sb * a.dy_px + b.dx_px, sb * a.dx_px + cb * a.dy_px + b.dy_px,
            a.angle_rad + b.angle_rad};
}

RigidTransform inverse(const RigidTransform& t) {
    // p - c = R^-1 (q - c - t): rotation by -a, translation -R^-1 t.
    const double c = std::cos(t.angle_rad), s = std::sin(t.angle_rad);
    return {-(c * t.dx_px + s * t.dy_px), -(-s * t.dx_px + c * t.dy_px), -t.angle_rad};
}

cv::Point2d apply(const RigidTransform& t, const cv::Point2d& p, const cv::Point2d& c) {
    const double cs = std::cos(t.angle_rad), sn = std::sin(t.angle_rad);
    const cv::Point2d d = p - c;
    return {cs * d.x - sn * d.y + c.x + t.dx_px, sn * d.x + cs * d.y + c.y + t.dy_px};
}

cv::Matx23d to_matrix(const RigidTransform& t, const cv::Point2d& c) {
    const double cs = std::cos(t.angle_rad), sn = std::sin(t.angle_rad);
    // q = R p + (c - R c + t)
    return {cs, -sn, c.x - (cs * c.x - sn * c.y) + t.dx_px,
            sn, cs,  c.y - (sn * c.x + cs * c.y) + t.dy_px};
}

RigidTransform scaled(const RigidTransform& t, double s) {
    return {t.dx_px * s, t.dy_px * s, t.angle_rad};
}

// With q = c + zb (Rb (p - c) + tb) and p - c = za (Ra (x - c) + ta):
// q - c = zb za (Rb Ra (x - c) + Rb ta + tb / za).
ZoomedTransform compose(const ZoomedTransform& b, const ZoomedTransform& a) {
    if (a.zoom == 1.0) return {compose(b.rigid, a.rigid), b.zoom};
    const RigidTransform shifted{b.rigid.dx_px / a.zoom, b.rigid.dy_px / a.zoom, b.rigid.angle_rad};
    return {compose(shifted, a.rigid), a.zoom * b.zoom};
}

// q - c = z (R (p - c) + t)  =>  p - c = R^-1 ((q - c) / z - t)
//                                  = (1/z) (R^-1 (q - c) - z R^-1 t).
ZoomedTransform inverse(const ZoomedTransform& t) {
    RigidTransform r = inverse(t.rigid);
    r.dx_px *= t.zoom;
    r.dy_px *= t.zoom;
    return {r, 1.0 / t.zoom};
}

cv::Point2d apply(const ZoomedTransform& t, const cv::Point2d& p, const cv::Point2d& c) {
    const cv::Point2d q = apply(t.rigid, p, c);
    return {c.x + t.zoom * (q.x - c.x), c.y + t.zoom * (q.y - c.y)};
}

cv::Matx23d to_matrix(const ZoomedTransform& t, const cv::Point2d& c) {
    const cv::Matx23d m = to_matrix(t.rigid, c);
    const double z = t.zoom;
    // q = c + z (m p - c)
    return {z * m(0, 0), z * m(0, 1), c.x + z * (m(0, 2) - c.x),
            z * m(1, 0), z * m(1, 1), c.y + z * (m(1, 2) - c.y)};
}

double deg_from_rad(double rad) {
    return rad * 180.0 / M_PI;
}
double rad_from_deg(double deg) {
    return deg * M_PI / 180.0;
}

}  // namespace disstab
