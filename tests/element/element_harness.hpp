// Shared fixture of the element tests (test_disstab.cpp, the reliability
// tests test_lifecycle.cpp, test_bad_input.cpp, test_gaps.cpp,
// test_errors.cpp, test_properties_stress.cpp, and the users of
// stabilized_output.hpp): the element in a GstHarness with a bus,
// frames from OpenCV images, and the `disstab` messages parsed with every
// field checked for presence, type and finiteness.
//
// Include this after the C++ standard and OpenCV headers: it pulls in
// gstcheck.h, whose macros (fail, ...) clash with the C++ library.
#pragma once

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "disstab/rigid_transform.hpp"
#include "synthetic/synthetic_scene.hpp"
#include "video_frames.hpp"

#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <gst/video/video.h>

namespace element_test {

/// One `disstab` message (docs/element.md). Angles in degrees, as posted;
/// the transforms below convert them back to radians.
struct Motion {
    guint64 timestamp = 0, stream_time = 0, running_time = 0;
    double dx = 0, dy = 0, dtheta = 0, confidence = 0;
    double correction_x = 0, correction_y = 0, correction_theta = 0;
    double path_x = 0, path_y = 0, path_theta = 0;
    double smoothed_x = 0, smoothed_y = 0, smoothed_theta = 0;
    double zoom = 1, dzoom = 1;
    bool analysed = false, reanchored = false, limited = false;

    double correction_shift() const { return std::hypot(correction_x, correction_y); }
    disstab::RigidTransform correction() const {
        return {correction_x, correction_y, disstab::rad_from_deg(correction_theta)};
    }
    disstab::RigidTransform path() const {
        return {path_x, path_y, disstab::rad_from_deg(path_theta)};
    }
    disstab::RigidTransform smoothed() const {
        return {smoothed_x, smoothed_y, disstab::rad_from_deg(smoothed_theta)};
    }
    /// The correction with the zoom applied after it.
    disstab::ZoomedTransform applied() const { return {correction(), zoom}; }
};

/// The gdouble fields every `disstab` message carries.
inline const std::vector<const char*>& motion_double_fields() {
    static const std::vector<const char*> fields = {
        "dx",
        "dy",
        "dtheta",
        "confidence",
        "correction-x",
        "correction-y",
        "correction-theta",
        "path-x",
        "path-y",
        "path-theta",
        "smoothed-x",
        "smoothed-y",
        "smoothed-theta",
        "zoom",
        "dzoom",
    };
    return fields;
}

/// Fails unless every field is present with its type, every gdouble is
/// finite (no NaN, no inf) and the confidence is within 0..1.
inline Motion parse_motion(const GstStructure* s) {
    for (const char* f : {"timestamp", "stream-time", "running-time"})
        fail_unless(gst_structure_has_field_typed(s, f, G_TYPE_UINT64),
                    "field %s missing or not a guint64", f);
    for (const char* f : {"analysed", "reanchored", "limited"})
        fail_unless(gst_structure_has_field_typed(s, f, G_TYPE_BOOLEAN),
                    "field %s missing or not a gboolean", f);
    // Every gdouble of the message, also fields added after this test was
    // written, must be finite.
    for (int i = 0; i < gst_structure_n_fields(s); ++i) {
        const char* name = gst_structure_nth_field_name(s, i);
        const GValue* v = gst_structure_get_value(s, name);
        if (G_VALUE_HOLDS_DOUBLE(v))
            fail_unless(std::isfinite(g_value_get_double(v)), "field %s is %f", name,
                        g_value_get_double(v));
        if (G_VALUE_HOLDS_FLOAT(v))
            fail_unless(std::isfinite(g_value_get_float(v)), "field %s is %f", name,
                        g_value_get_float(v));
    }
    std::vector<double> d;
    for (const char* f : motion_double_fields()) {
        fail_unless(gst_structure_has_field_typed(s, f, G_TYPE_DOUBLE),
                    "field %s missing or not a gdouble", f);
        double v = 0;
        gst_structure_get_double(s, f, &v);
        d.push_back(v);
    }
    Motion m;
    gst_structure_get_uint64(s, "timestamp", &m.timestamp);
    gst_structure_get_uint64(s, "stream-time", &m.stream_time);
    gst_structure_get_uint64(s, "running-time", &m.running_time);
    m.dx = d[0], m.dy = d[1], m.dtheta = d[2], m.confidence = d[3];
    m.correction_x = d[4], m.correction_y = d[5], m.correction_theta = d[6];
    m.path_x = d[7], m.path_y = d[8], m.path_theta = d[9];
    m.smoothed_x = d[10], m.smoothed_y = d[11], m.smoothed_theta = d[12];
    m.zoom = d[13], m.dzoom = d[14];
    fail_unless(m.confidence >= 0.0 && m.confidence <= 1.0, "confidence %f outside 0..1",
                m.confidence);
    gboolean b = FALSE;
    gst_structure_get_boolean(s, "analysed", &b);
    m.analysed = b;
    gst_structure_get_boolean(s, "reanchored", &b);
    m.reanchored = b;
    gst_structure_get_boolean(s, "limited", &b);
    m.limited = b;
    return m;
}

inline GstClockTime frame_pts(guint64 index) {
    return gst_util_uint64_scale(index, GST_SECOND * kFpsD, kFpsN);
}

/// The element in a harness with a bus, fed with caps for `info`. The
/// harness sets the element to PLAYING as it is created: by default the
/// properties are set in PLAYING, before the first frame; with
/// `before_start` they are set on the element before the harness starts it.
class Stream {
public:
    Stream(const GstVideoInfo& info,
           std::initializer_list<std::pair<const char*, const char*>> props,
           bool before_start = false)
        : info_(info) {
        if (before_start) {
            GstElement* e = gst_element_factory_make("disstab", nullptr);
            fail_unless(e != nullptr);
            for (const auto& p : props) gst_util_set_object_arg(G_OBJECT(e), p.first, p.second);
            h_ = gst_harness_new_with_element(e, "sink", "src");
            gst_object_unref(e);
        } else {
            h_ = gst_harness_new("disstab");
            for (const auto& p : props)
                gst_util_set_object_arg(G_OBJECT(h_->element), p.first, p.second);
        }
        bus_ = gst_bus_new();
        gst_element_set_bus(h_->element, bus_);
        gst_harness_set_src_caps(h_, gst_video_info_to_caps(&info_));
    }
    ~Stream() {
        drop_messages();
        gst_element_set_bus(h_->element, nullptr);
        gst_object_unref(bus_);
        gst_harness_teardown(h_);
    }
    Stream(const Stream&) = delete;
    Stream& operator=(const Stream&) = delete;

    GstHarness* harness() const { return h_; }
    GstElement* element() const { return h_->element; }
    const GstVideoInfo& info() const { return info_; }

    /// New caps from now on (the element drains what it holds first).
    void set_caps(const GstVideoInfo& info) {
        info_ = info;
        gst_harness_set_src_caps(h_, gst_video_info_to_caps(&info_));
    }

    GstBuffer* frame(const cv::Mat& image, guint64 index) const {
        GstBuffer* buf = make_frame(info_, image);
        stamp(buf, index);
        return buf;
    }

    GstFlowReturn push_buffer(GstBuffer* buf) { return gst_harness_push(h_, buf); }

    /// Push an image as frame `index` (timestamps from the index).
    void push(const cv::Mat& image, guint64 index, bool discont = false) {
        GstBuffer* buf = frame(image, index);
        if (discont) GST_BUFFER_FLAG_SET(buf, GST_BUFFER_FLAG_DISCONT);
        fail_unless_equals_int(push_buffer(buf), GST_FLOW_OK);
    }

    void push_all(const std::vector<cv::Mat>& images) {
        for (size_t i = 0; i < images.size(); ++i) push(images[i], i);
    }

    /// Everything output so far, oldest first (caller unrefs).
    std::vector<GstBuffer*> pull_all() {
        std::vector<GstBuffer*> out;
        while (GstBuffer* b = gst_harness_try_pull(h_)) out.push_back(b);
        return out;
    }

    /// EOS, then every output (held frames come out on EOS).
    std::vector<GstBuffer*> finish() {
        fail_unless(gst_harness_push_event(h_, gst_event_new_eos()));
        return pull_all();
    }

    /// Every `disstab` message so far, each checked by parse_motion().
    std::vector<Motion> motions() {
        collect();
        std::vector<Motion> out;
        for (GstMessage* m : messages_) {
            if (GST_MESSAGE_TYPE(m) != GST_MESSAGE_ELEMENT) continue;
            const GstStructure* s = gst_message_get_structure(m);
            if (gst_structure_has_name(s, "disstab")) out.push_back(parse_motion(s));
        }
        return out;
    }

    int count(GstMessageType type) {
        collect();
        return int(std::count_if(messages_.begin(), messages_.end(),
                                 [type](GstMessage* m) { return GST_MESSAGE_TYPE(m) == type; }));
    }

    /// The first message of `type` (owned by this object), or nullptr.
    GstMessage* first(GstMessageType type) {
        collect();
        for (GstMessage* m : messages_)
            if (GST_MESSAGE_TYPE(m) == type) return m;
        return nullptr;
    }

    void drop_messages() {
        collect();
        for (GstMessage* m : messages_) gst_message_unref(m);
        messages_.clear();
    }

private:
    void collect() {
        while (GstMessage* m = gst_bus_pop(bus_)) messages_.push_back(m);
    }

    GstVideoInfo info_;
    GstHarness* h_ = nullptr;
    GstBus* bus_ = nullptr;
    std::vector<GstMessage*> messages_;
};

inline void unref_all(std::vector<GstBuffer*>& buffers) {
    for (GstBuffer* b : buffers) gst_buffer_unref(b);
    buffers.clear();
}

/// Shaky footage of the synthetic scene (known camera poses).
struct Shaky {
    std::vector<disstab::RigidTransform> poses;
    std::vector<cv::Mat> images;
};

inline Shaky shaky(cv::Size size, int count, bool colour = false, double jitter_px = 4.0,
                   double jitter_deg = 0.5, std::uint64_t scene_seed = 11) {
    disstab::synth::SyntheticScene scene(size, scene_seed, colour);
    disstab::synth::ShakeProfile profile;
    profile.jitter_px = jitter_px;
    profile.jitter_deg = jitter_deg;
    profile.seed = 7;
    Shaky s;
    s.poses = disstab::synth::camera_path(profile, count);
    for (int i = 0; i < count; ++i) s.images.push_back(scene.render(s.poses[i], i));
    return s;
}

/// The five estimators, by nick.
inline const std::vector<const char*>& method_nicks() {
    static const std::vector<const char*> nicks = {"kmeans", "block", "phase", "harris",
                                                   "anisotropy"};
    return nicks;
}

}  // namespace element_test
