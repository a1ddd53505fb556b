#include "estimators/kmeans_2d.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace disstab {

namespace {

// cv::hal::normL2Sqr_ for n = 2: float, t0^2 then t1^2 added to 0 (no fused
// multiply-add: this file is built for the baseline target, as that
// function's tail loop is).
inline float dist2(const float* a, const float* b) {
    const float t0 = a[0] - b[0], t1 = a[1] - b[1];
    float d = 0.f;
    d += t0 * t0;
    d += t1 * t1;
    return d;
}

// OpenCV's generateCentersPP: the first centre uniform, each further one
// the best of `trials` draws weighted by the squared distance to the
// nearest centre so far.
void seed_centres(const float* data, int n, int k, cv::RNG& rng, float* centres,
                  std::vector<float>& buffer) {
    constexpr int trials = 3;
    std::vector<int> chosen(std::size_t(k), 0);
    buffer.resize(3 * std::size_t(n));
    float* dist = buffer.data();
    float* tdist = dist + n;
    float* tdist2 = tdist + n;
    double sum0 = 0;
    chosen[0] = int(unsigned(rng) % unsigned(n));
    for (int i = 0; i < n; ++i) {
        dist[i] = dist2(data + 2 * i, data + 2 * chosen[0]);
        sum0 += dist[i];
    }
    for (int c = 1; c < k; ++c) {
        double best_sum = DBL_MAX;
        int best = -1;
        for (int t = 0; t < trials; ++t) {
            double p = double(rng) * sum0;
            int ci = 0;
            for (; ci < n - 1; ++ci) {
                p -= dist[ci];
                if (p <= 0) break;
            }
            const float* q = data + 2 * ci;
            int i = 0;
#if defined(__SSE2__)
            // std::min(d, dist) is (dist < d) ? dist : d, which is minps(dist, d).
            const __m128 qx = _mm_set1_ps(q[0]), qy = _mm_set1_ps(q[1]);
            for (; i + 4 <= n; i += 4) {
                const __m128 p01 = _mm_loadu_ps(data + 2 * i), p23 = _mm_loadu_ps(data + 2 * i + 4);
                const __m128 t0 = _mm_sub_ps(_mm_shuffle_ps(p01, p23, _MM_SHUFFLE(2, 0, 2, 0)), qx);
                const __m128 t1 = _mm_sub_ps(_mm_shuffle_ps(p01, p23, _MM_SHUFFLE(3, 1, 3, 1)), qy);
                const __m128 d = _mm_add_ps(_mm_mul_ps(t0, t0), _mm_mul_ps(t1, t1));
                _mm_storeu_ps(tdist2 + i, _mm_min_ps(_mm_loadu_ps(dist + i), d));
            }
#endif
            for (; i < n; ++i) tdist2[i] = std::min(dist2(data + 2 * i, q), dist[i]);
            double s = 0;  // in order, as OpenCV 4.6 sums it
            for (int i = 0; i < n; ++i) s += tdist2[i];
            if (s < best_sum) {
                best_sum = s;
                best = ci;
                std::swap(tdist, tdist2);
            }
        }
        if (best < 0) CV_Error(cv::Error::StsNoConv, "kmeans_2d: no centre (huge or NaN values?)");
        chosen[std::size_t(c)] = best;
        sum0 = best_sum;
        std::swap(dist, tdist);
    }
    for (int c = 0; c < k; ++c) {
        centres[2 * c] = data[2 * chosen[std::size_t(c)]];
        centres[2 * c + 1] = data[2 * chosen[std::size_t(c)] + 1];
    }
}

// The assignment pass: each point to its nearest centre, the first of
// equals, as OpenCV's loop compares them (a double of each float distance,
// `min > d`). Four points at a time in SSE2 (the x86-64 baseline): the
// distances are the same float operations lane by lane (no fused
// multiply-add, see dist2), and a float comparison orders them as their
// doubles do; a running minimum that starts at +inf takes no infinite
// distance, as OpenCV's DBL_MAX does not, so the labels are its labels.
// (The minimum distances themselves are not kept: the last pass recomputes
// them.) Most of the gap statistic's cost was this loop.
void assign_labels(const float* x, int n, const float* centres, int k, int* labels) {
    int i = 0;
#if defined(__SSE2__)
    for (; i + 4 <= n; i += 4) {
        const __m128 p01 = _mm_loadu_ps(x + 2 * i), p23 = _mm_loadu_ps(x + 2 * i + 4);
        const __m128 px = _mm_shuffle_ps(p01, p23, _MM_SHUFFLE(2, 0, 2, 0));
        const __m128 py = _mm_shuffle_ps(p01, p23, _MM_SHUFFLE(3, 1, 3, 1));
        __m128 best_d = _mm_set1_ps(HUGE_VALF);
        __m128i best_c = _mm_setzero_si128();
        for (int c = 0; c < k; ++c) {
            const __m128 t0 = _mm_sub_ps(px, _mm_set1_ps(centres[2 * c]));
            const __m128 t1 = _mm_sub_ps(py, _mm_set1_ps(centres[2 * c + 1]));
            const __m128 d = _mm_add_ps(_mm_mul_ps(t0, t0), _mm_mul_ps(t1, t1));
            const __m128 closer = _mm_cmpgt_ps(best_d, d);
            best_d = _mm_or_ps(_mm_and_ps(closer, d), _mm_andnot_ps(closer, best_d));
            const __m128i mask = _mm_castps_si128(closer);
            best_c = _mm_or_si128(_mm_and_si128(mask, _mm_set1_epi32(c)),
                                  _mm_andnot_si128(mask, best_c));
        }
        _mm_storeu_si128(reinterpret_cast<__m128i*>(labels + i), best_c);
    }
#endif
    for (; i < n; ++i) {
        const float* p = x + 2 * i;
        int best = 0;
        double min_dist = DBL_MAX;
        for (int c = 0; c < k; ++c) {
            const double d = dist2(p, centres + 2 * c);
            if (min_dist > d) {
                min_dist = d;
                best = c;
            }
        }
        labels[i] = best;
    }
}

}  // namespace

double kmeans_2d(const cv::Mat& data, int k, int attempts, int max_iterations, double epsilon,
                 cv::Mat& labels_out) {
    CV_Assert(data.type() == CV_32FC1 && data.cols == 2 && data.isContinuous());
    const int n = data.rows;
    CV_Assert(k >= 2 && k <= n);
    const float* x = data.ptr<float>();
    attempts = std::max(attempts, 1);
    const double eps2 = std::max(epsilon, 0.) * std::max(epsilon, 0.);
    const int max_count = std::min(std::max(max_iterations, 2), 100);

    labels_out.create(n, 1, CV_32S);
    thread_local std::vector<int> labels;
    thread_local std::vector<double> dists;
    thread_local std::vector<float> centre_buf, seed_buf;
    thread_local std::vector<int> counters;
    labels.resize(std::size_t(n));
    dists.resize(std::size_t(n));
    centre_buf.resize(4 * std::size_t(k));
    counters.resize(std::size_t(k));
    float* centres = centre_buf.data();
    float* old_centres = centres + 2 * k;
    cv::RNG& rng = cv::theRNG();

    double best_compactness = DBL_MAX;
    for (int a = 0; a < attempts; ++a) {
        double compactness = 0;
        for (int iter = 0;;) {
            double max_shift = iter == 0 ? DBL_MAX : 0.0;
            std::swap(centres, old_centres);
            if (iter == 0) {
                seed_centres(x, n, k, rng, centres, seed_buf);
            } else {
                std::fill(centres, centres + 2 * k, 0.f);
                std::fill(counters.begin(), counters.end(), 0);
                for (int i = 0; i < n; ++i) {
                    float* c = centres + 2 * labels[std::size_t(i)];
                    c[0] += x[2 * i];
                    c[1] += x[2 * i + 1];
                    ++counters[std::size_t(labels[std::size_t(i)])];
                }
                for (int c = 0; c < k; ++c) {
                    if (counters[std::size_t(c)] != 0) continue;
                    // An empty cluster takes the point of the biggest one
                    // farthest from its mean.
                    int max_c = 0;
                    for (int c1 = 1; c1 < k; ++c1)
                        if (counters[std::size_t(max_c)] < counters[std::size_t(c1)]) max_c = c1;
                    double max_dist = 0;
                    int farthest = -1;
                    float* base = centres + 2 * max_c;
                    const float scale = 1.f / float(counters[std::size_t(max_c)]);
                    const float mean[2] = {base[0] * scale, base[1] * scale};
                    for (int i = 0; i < n; ++i) {
                        if (labels[std::size_t(i)] != max_c) continue;
                        const double d = dist2(x + 2 * i, mean);
                        if (max_dist <= d) {
                            max_dist = d;
                            farthest = i;
                        }
                    }
                    --counters[std::size_t(max_c)];
                    ++counters[std::size_t(c)];
                    labels[std::size_t(farthest)] = c;
                    float* cur = centres + 2 * c;
                    base[0] -= x[2 * farthest];
                    base[1] -= x[2 * farthest + 1];
                    cur[0] += x[2 * farthest];
                    cur[1] += x[2 * farthest + 1];
                }
                for (int c = 0; c < k; ++c) {
                    float* centre = centres + 2 * c;
                    CV_Assert(counters[std::size_t(c)] != 0);
                    const float scale = 1.f / float(counters[std::size_t(c)]);
                    centre[0] *= scale;
                    centre[1] *= scale;
                    if (iter > 0) {
                        const double t0 = centre[0] - old_centres[2 * c];
                        const double t1 = centre[1] - old_centres[2 * c + 1];
                        double d = 0;
                        d += t0 * t0;
                        d += t1 * t1;
                        max_shift = std::max(max_shift, d);
                    }
                }
            }
            const bool last = ++iter == std::max(max_count, 2) || max_shift <= eps2;
            if (last) {
                // labels kept (no reassignment: no cluster may empty)
                for (int i = 0; i < n; ++i)
                    dists[std::size_t(i)] = dist2(x + 2 * i, centres + 2 * labels[std::size_t(i)]);
                // summed by cv::sum, as cv::kmeans does (its order of
                // additions)
                compactness = cv::sum(cv::Mat(1, n, CV_64F, dists.data()))[0];
                break;
            }
            assign_labels(x, n, centres, k, labels.data());
        }
        if (compactness < best_compactness) {
            best_compactness = compactness;
            std::copy(labels.begin(), labels.end(), labels_out.ptr<int>());
        }
    }
    return best_compactness;
}

}  // namespace disstab
