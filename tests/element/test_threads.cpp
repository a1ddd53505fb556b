// threads (issue 7): the output does not depend on the number of threads.
// Every method, both kmeans flows, the translation fast path of the warp,
// an edge mode and an input larger than the analysis cap: threads=1 and
// threads=2 give the same bytes in every plane and the same messages.
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "element_harness.hpp"

using namespace element_test;

namespace {

struct Output {
    std::vector<GstBuffer*> buffers;
    std::vector<Motion> motions;
};

Output run(const GstVideoInfo& info, const Shaky& seq, const std::string& threads,
           const std::vector<std::pair<std::string, std::string>>& props) {
    Stream s(info, {{"post-messages", "true"}, {"threads", threads.c_str()}});
    for (const auto& p : props)
        gst_util_set_object_arg(G_OBJECT(s.element()), p.first.c_str(), p.second.c_str());
    s.push_all(seq.images);
    Output out;
    out.buffers = s.finish();
    out.motions = s.motions();
    return out;
}

struct Case {
    std::vector<std::pair<std::string, std::string>> props;
    int width, height;
};

const Case kCases[] = {
    {{{"method", "kmeans"}, {"kmeans-flow", "dis"}}, 320, 240},
    {{{"method", "kmeans"}, {"kmeans-flow", "dis-fine"}}, 320, 240},
    {{{"method", "kmeans"}, {"kmeans-flow", "farneback"}}, 320, 240},
    {{{"method", "block"}}, 320, 240},
    {{{"method", "phase"}}, 320, 240},
    {{{"method", "harris"}}, 320, 240},
    {{{"method", "anisotropy"}}, 320, 240},
    {{{"method", "kmeans"}, {"motion-model", "translation"}, {"border", "replicate"}}, 320, 240},
    {{{"method", "block"}, {"motion-model", "translation"}}, 1280, 720},
    {{{"method", "kmeans"}}, 1280, 720},
};

}  // namespace

GST_START_TEST(test_threads_bit_identical) {
    const Case& c = kCases[__i__];
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_I420, c.width, c.height);
    const Shaky seq = shaky({c.width, c.height}, 10, true, 4.0 * c.width / 320.0, 0.5);
    Output one = run(info, seq, "1", c.props);
    Output two = run(info, seq, "2", c.props);
    fail_unless_equals_int(int(one.buffers.size()), int(seq.images.size()));
    fail_unless_equals_int(int(two.buffers.size()), int(seq.images.size()));
    fail_unless_equals_int(int(one.motions.size()), int(two.motions.size()));
    int warped = 0;
    for (size_t i = 0; i < one.buffers.size(); ++i) {
        fail_unless(frames_identical(one.buffers[i], two.buffers[i], info),
                    "case %d frame %zu differs", __i__, i);
        const Motion &a = one.motions[i], &b = two.motions[i];
        fail_unless(a.dx == b.dx && a.dy == b.dy && a.dtheta == b.dtheta &&
                        a.confidence == b.confidence && a.correction_x == b.correction_x &&
                        a.correction_theta == b.correction_theta,
                    "case %d frame %zu: motion differs", __i__, i);
        warped += !a.correction().is_identity();
    }
    // ...and the comparison has teeth: frames were warped.
    fail_unless(warped >= int(seq.images.size()) / 2, "case %d: only %d warped frames", __i__,
                warped);
    unref_all(one.buffers);
    unref_all(two.buffers);
}
GST_END_TEST;

static Suite* threads_suite() {
    Suite* s = suite_create("threads");
    TCase* tc = tcase_create("threads");
    tcase_set_timeout(tc, 300);
    suite_add_tcase(s, tc);
    tcase_add_loop_test(tc, test_threads_bit_identical, 0, G_N_ELEMENTS(kCases));
    return s;
}

GST_CHECK_MAIN(threads);
