// Shared by the border, tripod, transform-file and meta tests: the per-frame
// `disstab` messages (element_harness.hpp's Motion, parse_motion), popped
// straight from the element's bus, and the outputs of a stream pushed
// through a Stream (element_harness.hpp).
//
// Include after element_harness.hpp.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace element_test {

/// Every `disstab` message on the element's bus so far, in order, each
/// checked by parse_motion(). Pops the bus: do not mix with
/// Stream::motions() on the same stream.
inline std::vector<Motion> pop_frame_messages(GstElement* element,
                                              std::vector<GstMessage*>* others = nullptr) {
    std::vector<Motion> out;
    GstBus* bus = gst_element_get_bus(element);
    fail_unless(bus != nullptr);
    while (GstMessage* m = gst_bus_pop(bus)) {
        const GstStructure* s = gst_message_get_structure(m);
        if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ELEMENT && s &&
            gst_structure_has_name(s, "disstab")) {
            out.push_back(parse_motion(s));
            gst_message_unref(m);
        } else if (others) {
            others->push_back(m);
        } else {
            gst_message_unref(m);
        }
    }
    gst_object_unref(bus);
    return out;
}

/// An image with its intensities squeezed into lo..hi (grey or BGR), so a
/// black border pixel (0 or 16) can be told from content.
inline cv::Mat squeezed(const cv::Mat& image, double lo, double hi) {
    cv::Mat out;
    image.convertTo(out, CV_8U, (hi - lo) / 255.0, lo);
    return out;
}

/// Pushes `images` (timestamps from the index), EOS, and returns every
/// output buffer; the messages stay on the bus.
inline std::vector<GstBuffer*> run_through(Stream& stream, const std::vector<cv::Mat>& images) {
    stream.push_all(images);
    return stream.finish();
}

/// The smallest value of a plane.
inline double min_value(const cv::Mat& m) {
    double lo = 0;
    cv::minMaxLoc(m.reshape(1), &lo);
    return lo;
}

}  // namespace element_test
