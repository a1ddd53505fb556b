// Properties under load: every property that may change in PLAYING (found
// from the param specs, so a new one is hammered too) is set from two
// threads each, alternating two valid values, while 1200 buffers stream.
// Nothing may crash, no frame may be lost, duplicated or reordered, no
// error may be posted, every message must be finite, and after the
// hammering the last values set are the ones in force from the next frame.
// Out-of-range values are refused by the param specs.

#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "element_harness.hpp"

using namespace element_test;

static std::vector<GParamSpec*> playing_properties(GstElement* e) {
    guint n = 0;
    GParamSpec** specs = g_object_class_list_properties(G_OBJECT_GET_CLASS(e), &n);
    std::vector<GParamSpec*> out;
    for (guint i = 0; i < n; ++i)
        if ((specs[i]->flags & GST_PARAM_MUTABLE_PLAYING) && (specs[i]->flags & G_PARAM_WRITABLE) &&
            specs[i]->owner_type == G_OBJECT_TYPE(e))
            out.push_back(specs[i]);
    g_free(specs);
    return out;
}

/// Two valid values of a property: its default, and one near its minimum
/// (enums: the first and the last value; booleans: both).
static bool two_values(GParamSpec* p, GValue* a, GValue* b) {
    const GType t = G_PARAM_SPEC_VALUE_TYPE(p);
    g_value_init(a, t);
    g_value_init(b, t);
    if (G_IS_PARAM_SPEC_ENUM(p)) {
        GEnumClass* c = G_PARAM_SPEC_ENUM(p)->enum_class;
        g_value_set_enum(a, c->values[0].value);
        g_value_set_enum(b, c->values[c->n_values - 1].value);
    } else if (G_IS_PARAM_SPEC_BOOLEAN(p)) {
        g_value_set_boolean(a, FALSE);
        g_value_set_boolean(b, TRUE);
    } else if (G_IS_PARAM_SPEC_DOUBLE(p)) {
        GParamSpecDouble* d = G_PARAM_SPEC_DOUBLE(p);
        g_value_set_double(a, d->default_value);
        g_value_set_double(b, d->minimum + (d->maximum - d->minimum) * 1e-3);
    } else if (G_IS_PARAM_SPEC_UINT(p)) {
        GParamSpecUInt* u = G_PARAM_SPEC_UINT(p);
        g_value_set_uint(a, u->minimum);
        g_value_set_uint(b, u->minimum + MAX((u->maximum - u->minimum) / 24, 1u));
    } else if (G_IS_PARAM_SPEC_INT(p)) {
        GParamSpecInt* u = G_PARAM_SPEC_INT(p);
        g_value_set_int(a, u->minimum);
        g_value_set_int(b, u->minimum + MAX((u->maximum - u->minimum) / 24, 1));
    } else {
        g_value_unset(a);
        g_value_unset(b);
        return false;
    }
    return true;
}

GST_START_TEST(test_hammer_every_playing_property) {
    const int n = 1200, w = 128, h = 96;
    const GstVideoInfo info = video_info(GST_VIDEO_FORMAT_I420, w, h);
    const Shaky seq = shaky({w, h}, 24, true, 2.0, 0.3);
    Stream s(info, {{"post-messages", "true"}});

    std::vector<GstHarnessThread*> threads;
    std::vector<std::string> names;
    for (GParamSpec* p : playing_properties(s.element())) {
        GValue a = G_VALUE_INIT, b = G_VALUE_INIT;
        if (!two_values(p, &a, &b)) continue;
        names.push_back(p->name);
        // post-messages stays on: the messages are what is checked
        if (names.back() == "post-messages") g_value_set_boolean(&a, TRUE);
        threads.push_back(gst_harness_stress_property_start_full(s.harness(), p->name, &a, 500));
        threads.push_back(gst_harness_stress_property_start_full(s.harness(), p->name, &b, 700));
        g_value_unset(&a);
        g_value_unset(&b);
    }
    fail_unless(names.size() >= 15, "only %zu properties to hammer", names.size());

    std::vector<GstClockTime> out_pts;
    for (int i = 0; i < n; ++i) {
        s.push(seq.images[i % seq.images.size()], i);
        for (GstBuffer* b : s.pull_all()) {
            out_pts.push_back(GST_BUFFER_PTS(b));
            gst_buffer_unref(b);
        }
        if (i % 100 == 0) s.motions();  // every message so far is parsed and checked
    }
    guint sets = 0;
    for (GstHarnessThread* t : threads) sets += gst_harness_stress_thread_stop(t);
    fail_unless(sets > threads.size(), "the threads hardly ran (%u sets)", sets);

    // The last word: a configuration that shows itself in the output.
    g_object_set(s.element(), "lookahead", 2u, "analysis-scale", 0.5, "max-shift-x", 1.0,
                 "max-shift-y", 1.0, "max-angle", 0.5, "tripod", FALSE, nullptr);
    gst_util_set_object_arg(G_OBJECT(s.element()), "smoother", "moving-average");
    gst_util_set_object_arg(G_OBJECT(s.element()), "border", "black");
    const size_t before_final = s.motions().size();
    const int extra = 12;
    int released = 0;
    for (int i = n; i < n + extra; ++i) {
        s.push(seq.images[i % seq.images.size()], i);
        std::vector<GstBuffer*> got = s.pull_all();
        for (GstBuffer* b : got) {
            out_pts.push_back(GST_BUFFER_PTS(b));
            gst_buffer_unref(b);
        }
        // from the second frame on, each frame in releases one: held 2
        if (i >= n + 3) fail_unless_equals_int(got.size(), 1);
        released += int(got.size());
    }
    for (GstBuffer* b : s.finish()) {
        out_pts.push_back(GST_BUFFER_PTS(b));
        gst_buffer_unref(b);
    }

    fail_unless_equals_int(out_pts.size(), n + extra);
    for (size_t k = 0; k < out_pts.size(); ++k) fail_unless_equals_uint64(out_pts[k], frame_pts(k));
    const auto m = s.motions();
    fail_unless_equals_int(m.size(), n + extra);
    // One message per frame, in order: m[k] is frame k. The final settings
    // are in force from the first frame pushed after them (frame n); the
    // frames still held then (up to the hammered look-ahead, 5) come out
    // after them, finished with the settings they were taken in under.
    fail_unless(before_final <= size_t(n));
    for (size_t k = size_t(n); k < m.size(); ++k)
        fail_unless(
            std::abs(m[k].correction_x) <= 1.0 + 1e-9 && std::abs(m[k].correction_y) <= 1.0 + 1e-9,
            "frame %zu after the final settings: correction (%.2f, %.2f) beyond 1 px", k,
            m[k].correction_x, m[k].correction_y);
    GstQuery* q = gst_query_new_latency();
    fail_unless(gst_element_query(s.element(), q));
    GstClockTime min = 0;
    gst_query_parse_latency(q, nullptr, &min, nullptr);
    gst_query_unref(q);
    fail_unless(min >= gst_util_uint64_scale_int_ceil(2 * GST_SECOND, kFpsD, kFpsN),
                "latency %" GST_TIME_FORMAT " after lookahead=2", GST_TIME_ARGS(min));
    fail_unless_equals_int(s.count(GST_MESSAGE_ERROR), 0);
    g_print("%zu properties, %u sets, %d released after the final settings\n", names.size(), sets,
            released);
}
GST_END_TEST;

/// Values outside a param spec's range (or not in an enum) are refused
/// with a warning and leave the property as it was.
GST_START_TEST(test_out_of_range_refused) {
    GstElement* e = gst_element_factory_make("disstab", nullptr);
    fail_unless(e != nullptr, "no disstab element");
    guint n = 0;
    GParamSpec** specs = g_object_class_list_properties(G_OBJECT_GET_CLASS(e), &n);
    int checked = 0;
    for (guint i = 0; i < n; ++i) {
        GParamSpec* p = specs[i];
        if (p->owner_type != G_OBJECT_TYPE(e) || !(p->flags & G_PARAM_WRITABLE)) continue;
        std::vector<GValue> bad;
        auto add = [&](GType t, auto set) {
            GValue v = G_VALUE_INIT;
            g_value_init(&v, t);
            set(&v);
            bad.push_back(v);
        };
        if (G_IS_PARAM_SPEC_DOUBLE(p)) {
            GParamSpecDouble* d = G_PARAM_SPEC_DOUBLE(p);
            add(G_TYPE_DOUBLE, [&](GValue* v) { g_value_set_double(v, d->maximum * 2 + 1); });
            if (d->minimum > -G_MAXDOUBLE)
                add(G_TYPE_DOUBLE, [&](GValue* v) {
                    g_value_set_double(v, d->minimum > 0 ? 0.0 : d->minimum - 1);
                });
        } else if (G_IS_PARAM_SPEC_UINT(p)) {
            GParamSpecUInt* u = G_PARAM_SPEC_UINT(p);
            if (u->maximum < G_MAXUINT)
                add(G_TYPE_UINT, [&](GValue* v) { g_value_set_uint(v, u->maximum + 1); });
        } else if (G_IS_PARAM_SPEC_ENUM(p)) {
            add(G_PARAM_SPEC_VALUE_TYPE(p), [&](GValue* v) { g_value_set_enum(v, 9999); });
        } else {
            continue;
        }
        for (GValue& v : bad) {
            GValue before = G_VALUE_INIT, after = G_VALUE_INIT;
            g_value_init(&before, G_PARAM_SPEC_VALUE_TYPE(p));
            g_value_init(&after, G_PARAM_SPEC_VALUE_TYPE(p));
            g_object_get_property(G_OBJECT(e), p->name, &before);
            gchar* shown = g_strdup_value_contents(&v);
            ASSERT_WARNING(g_object_set_property(G_OBJECT(e), p->name, &v));
            g_object_get_property(G_OBJECT(e), p->name, &after);
            fail_unless(g_param_values_cmp(p, &before, &after) == 0,
                        "%s took the out-of-range value %s", p->name, shown);
            g_free(shown);
            g_value_unset(&before);
            g_value_unset(&after);
            g_value_unset(&v);
            ++checked;
        }
    }
    g_free(specs);
    gst_object_unref(e);
    fail_unless(checked >= 15, "only %d out-of-range values tried", checked);
}
GST_END_TEST;

static Suite* stress_suite(void) {
    Suite* s = suite_create("disstab-properties-stress");
    TCase* tc = tcase_create("stress");
    tcase_set_timeout(tc, 240);
    suite_add_tcase(s, tc);
    tcase_add_test(tc, test_hammer_every_playing_property);
    tcase_add_test(tc, test_out_of_range_refused);
    return s;
}

GST_CHECK_MAIN(stress);
