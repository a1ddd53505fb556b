// A real network pipeline end to end, on the loopback interface only:
//
//   sender:   videotestsrc is-live ! x264enc ! rtph264pay ! [identity drop-probability] ! udpsink 127.0.0.1
//   receiver: udpsrc ! rtpjitterbuffer ! rtph264depay ! avdec_h264 ! videoconvert ! disstab ! x264enc ! mp4mux ! filesink
//   check:    filesrc ! qtdemux ! avdec_h264 ! fakesink
//
// Checked: every frame that reaches disstab comes out of it, in order, with
// strictly increasing timestamps; disstab restarts its camera path exactly
// on the frames that follow a hole (a DISCONT flag or a PTS step of more
// than 1.5 frames) and nowhere else, so RTP timestamp jitter does not
// restart it and a lost frame is not measured as motion; no error; the file
// plays back with every frame disstab output, timestamps increasing. With
// --loss P, RTP packets are dropped with probability P before udpsink: the
// receiver loses frames, and the same holds.
//
// Exit 0 on success, 1 on failure, 77 (meson: skipped) when a plugin is
// missing.

#include <gio/gio.h>
#include <gst/gst.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

namespace {

constexpr int kSkip = 77;
int failures = 0;

void check(bool ok, const char* what, const std::string& detail = "") {
    std::printf("%s: %s%s%s\n", ok ? "ok  " : "FAIL", what, detail.empty() ? "" : " -- ",
                detail.c_str());
    if (!ok) ++failures;
}

struct PadLog {
    std::mutex lock;
    std::vector<GstClockTime> pts;
    std::vector<bool> discont;
};

GstPadProbeReturn log_buffer(GstPad*, GstPadProbeInfo* info, gpointer data) {
    PadLog* log = static_cast<PadLog*>(data);
    GstBuffer* b = GST_PAD_PROBE_INFO_BUFFER(info);
    std::lock_guard<std::mutex> g(log->lock);
    log->pts.push_back(GST_BUFFER_PTS(b));
    log->discont.push_back(GST_BUFFER_IS_DISCONT(b));
    return GST_PAD_PROBE_OK;
}

void probe(GstElement* bin, const char* element, const char* pad, PadLog* log) {
    GstElement* e = gst_bin_get_by_name(GST_BIN(bin), element);
    GstPad* p = gst_element_get_static_pad(e, pad);
    gst_pad_add_probe(p, GST_PAD_PROBE_TYPE_BUFFER, log_buffer, log, nullptr);
    gst_object_unref(p);
    gst_object_unref(e);
}

struct Message {
    GstClockTime pts;
    bool analysed;
};

struct BusResult {
    std::vector<std::string> errors, warnings;
    std::vector<Message> motions;
    bool eos = false;
};

/// Pops everything on the bus for up to `timeout`; stops at EOS or ERROR.
void drain_bus(GstElement* pipeline, BusResult& r, GstClockTime timeout) {
    GstBus* bus = gst_element_get_bus(pipeline);
    const gint64 end = g_get_monotonic_time() + gint64(timeout / GST_USECOND);
    while (!r.eos && r.errors.empty()) {
        const gint64 left = end - g_get_monotonic_time();
        if (left <= 0) break;
        GstMessage* m = gst_bus_timed_pop(bus, GstClockTime(left) * GST_USECOND);
        if (!m) break;
        switch (GST_MESSAGE_TYPE(m)) {
            case GST_MESSAGE_ERROR:
            case GST_MESSAGE_WARNING: {
                GError* e = nullptr;
                gchar* dbg = nullptr;
                if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR)
                    gst_message_parse_error(m, &e, &dbg);
                else
                    gst_message_parse_warning(m, &e, &dbg);
                std::string text = std::string(GST_OBJECT_NAME(GST_MESSAGE_SRC(m))) + ": " +
                                   e->message + " (" + (dbg ? dbg : "") + ")";
                (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR ? r.errors : r.warnings).push_back(text);
                g_error_free(e);
                g_free(dbg);
                break;
            }
            case GST_MESSAGE_EOS:
                r.eos = true;
                break;
            case GST_MESSAGE_ELEMENT: {
                const GstStructure* s = gst_message_get_structure(m);
                if (gst_structure_has_name(s, "disstab")) {
                    guint64 pts = 0;
                    gboolean analysed = FALSE;
                    gst_structure_get_uint64(s, "timestamp", &pts);
                    gst_structure_get_boolean(s, "analysed", &analysed);
                    r.motions.push_back({pts, bool(analysed)});
                }
                break;
            }
            default:
                break;
        }
        gst_message_unref(m);
    }
    gst_object_unref(bus);
}

GstElement* launch(const std::string& desc) {
    GError* err = nullptr;
    GstElement* p = gst_parse_launch(desc.c_str(), &err);
    if (!p || err) {
        std::printf("FAIL: cannot build '%s': %s\n", desc.c_str(), err ? err->message : "?");
        std::exit(1);
    }
    return p;
}

bool strictly_increasing(const std::vector<GstClockTime>& v, std::string& where) {
    for (size_t i = 0; i < v.size(); ++i) {
        if (!GST_CLOCK_TIME_IS_VALID(v[i])) {
            where = "buffer " + std::to_string(i) + " has no PTS";
            return false;
        }
        if (i > 0 && v[i] <= v[i - 1]) {
            where = "buffer " + std::to_string(i) + ": " + std::to_string(v[i]) + " after " +
                    std::to_string(v[i - 1]);
            return false;
        }
    }
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    double loss = 0.0;
    int frames = 120;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--loss") && i + 1 < argc)
            loss = std::atof(argv[++i]);
        else if (!std::strcmp(argv[i], "--frames") && i + 1 < argc)
            frames = std::atoi(argv[++i]);
    }
    gst_init(&argc, &argv);

    for (const char* name : {"videotestsrc", "x264enc", "rtph264pay", "udpsink", "udpsrc",
                             "rtpjitterbuffer", "rtph264depay", "avdec_h264", "videoconvert",
                             "mp4mux", "qtdemux", "identity", "disstab"}) {
        GstElementFactory* f = gst_element_factory_find(name);
        if (!f) {
            std::printf("SKIP: no %s element (install the plugin to run this test)\n", name);
            return kSkip;
        }
        gst_object_unref(f);
    }

    // A socket on an ephemeral loopback port: no clash with anything else
    // running on the machine (other test runs in parallel included).
    GError* err = nullptr;
    GSocket* socket =
        g_socket_new(G_SOCKET_FAMILY_IPV4, G_SOCKET_TYPE_DATAGRAM, G_SOCKET_PROTOCOL_UDP, &err);
    GInetAddress* lo = g_inet_address_new_loopback(G_SOCKET_FAMILY_IPV4);
    GSocketAddress* addr = g_inet_socket_address_new(lo, 0);
    if (!socket || !g_socket_bind(socket, addr, FALSE, &err)) {
        std::printf("SKIP: cannot bind a UDP socket on 127.0.0.1: %s\n", err ? err->message : "?");
        return kSkip;
    }
    g_object_unref(addr);
    g_object_unref(lo);
    GSocketAddress* bound = g_socket_get_local_address(socket, nullptr);
    const guint16 port = g_inet_socket_address_get_port(G_INET_SOCKET_ADDRESS(bound));
    g_object_unref(bound);

    gchar* file = g_build_filename(
        g_get_tmp_dir(), ("disstab-rtp-" + std::to_string(getpid()) + ".mp4").c_str(), nullptr);
    const std::string out_path = file;
    g_free(file);

    const std::string receiver_desc =
        "udpsrc name=src "
        "caps=\"application/x-rtp,media=video,clock-rate=90000,encoding-name=H264,payload=96\" ! "
        "rtpjitterbuffer latency=200 ! rtph264depay ! avdec_h264 max-errors=-1 ! videoconvert ! "
        "video/x-raw,format=I420 ! disstab name=stab post-messages=true ! x264enc tune=zerolatency "
        "speed-preset=ultrafast ! mp4mux ! filesink location=" +
        out_path;
    GstElement* receiver = launch(receiver_desc);
    GstElement* src = gst_bin_get_by_name(GST_BIN(receiver), "src");
    g_object_set(src, "socket", socket, "close-socket", FALSE, nullptr);
    gst_object_unref(src);
    PadLog in, out;
    probe(receiver, "stab", "sink", &in);
    probe(receiver, "stab", "src", &out);

    char drop[64] = "";
    if (loss > 0) std::snprintf(drop, sizeof drop, "identity drop-probability=%.3f ! ", loss);
    const std::string sender_desc =
        "videotestsrc is-live=true num-buffers=" + std::to_string(frames) +
        " pattern=smpte horizontal-speed=3 ! video/x-raw,width=320,height=240,framerate=30/1 ! "
        "x264enc tune=zerolatency speed-preset=ultrafast key-int-max=30 ! rtph264pay pt=96 "
        "config-interval=1 "
        "mtu=600 ! " +
        std::string(drop) + "udpsink host=127.0.0.1 port=" + std::to_string(port) +
        " sync=false async=false";
    GstElement* sender = launch(sender_desc);

    BusResult rx, tx;
    if (gst_element_set_state(receiver, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE ||
        gst_element_set_state(sender, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
        std::printf("FAIL: cannot start the pipelines\n");
        return 1;
    }
    // The sender is live: `frames` at 30 fps, then EOS (which does not
    // cross UDP). Meanwhile the receiver's bus is watched for errors.
    const gint64 deadline =
        g_get_monotonic_time() + gint64(frames / 30.0 * 1e6) + 20 * G_USEC_PER_SEC;
    while (!tx.eos && tx.errors.empty() && rx.errors.empty() && g_get_monotonic_time() < deadline) {
        drain_bus(sender, tx, 100 * GST_MSECOND);
        drain_bus(receiver, rx, 100 * GST_MSECOND);
    }
    check(tx.eos && tx.errors.empty(), "sender ran to its end",
          tx.errors.empty() ? "" : tx.errors[0]);
    // Let the jitterbuffer (200 ms) and the decoder deliver what is in
    // flight, until nothing new arrives for 1 s.
    size_t seen = 0;
    for (int quiet = 0; quiet < 10 && rx.errors.empty();) {
        drain_bus(receiver, rx, 100 * GST_MSECOND);
        std::lock_guard<std::mutex> g(in.lock);
        quiet = in.pts.size() == seen ? quiet + 1 : 0;
        seen = in.pts.size();
    }
    gst_element_send_event(receiver, gst_event_new_eos());
    drain_bus(receiver, rx, 20 * GST_SECOND);
    check(rx.errors.empty(), "no error in the receiver", rx.errors.empty() ? "" : rx.errors[0]);
    check(rx.eos, "the receiver finished (EOS through disstab, the encoder and the muxer)");
    gst_element_set_state(sender, GST_STATE_NULL);
    gst_element_set_state(receiver, GST_STATE_NULL);
    gst_object_unref(sender);
    gst_object_unref(receiver);
    g_object_unref(socket);

    // 1. disstab: every frame in comes out, in order, timestamps increasing.
    const size_t n_in = in.pts.size(), n_out = out.pts.size();
    std::printf("frames: %d sent, %zu reached disstab, %zu left it\n", frames, n_in, n_out);
    check(n_in > 0, "frames reached disstab");
    if (loss == 0)
        check(n_in >= size_t(frames * 0.95), "no loss: (almost) every frame sent arrived",
              std::to_string(n_in) + " of " + std::to_string(frames));
    else
        check(n_in >= size_t(frames / 2), "with loss: most frames still arrive",
              std::to_string(n_in));
    check(n_out == n_in, "disstab output every frame it received",
          std::to_string(n_out) + " out, " + std::to_string(n_in) + " in");
    std::string where;
    check(strictly_increasing(out.pts, where), "disstab's output timestamps increase", where);
    bool same = n_in == n_out;
    for (size_t i = 0; same && i < n_in; ++i) same = in.pts[i] == out.pts[i];
    check(same, "disstab's output timestamps are its input's, in order");

    // 2. The camera path restarts exactly after holes.
    const GstClockTime frame = GST_SECOND / 30;
    size_t holes = 0, restarts = 0, mismatches = 0;
    std::string first_mismatch;
    check(rx.motions.size() == n_out, "one disstab message per output frame",
          std::to_string(rx.motions.size()) + " messages");
    for (size_t i = 0; i < std::min(rx.motions.size(), n_in); ++i) {
        const bool hole = i == 0 || in.discont[i] || in.pts[i] < in.pts[i - 1] ||
                          in.pts[i] - in.pts[i - 1] > frame * 3 / 2;
        holes += hole && i > 0;
        restarts += !rx.motions[i].analysed && i > 0;
        if (rx.motions[i].analysed == hole) {
            if (!mismatches)
                first_mismatch =
                    "frame " + std::to_string(i) + " (PTS step " +
                    std::to_string(i ? (gint64(in.pts[i]) - gint64(in.pts[i - 1])) / 1000000 : 0) +
                    " ms, discont " + std::to_string(in.discont[i]) + ") analysed " +
                    std::to_string(rx.motions[i].analysed);
            ++mismatches;
        }
    }
    std::printf("holes in the received stream: %zu; path restarts: %zu\n", holes, restarts);
    check(mismatches == 0, "the path restarts after every hole and nowhere else", first_mismatch);
    if (loss > 0)
        check(holes > 0, "the injected loss made holes (else this variant tests nothing)");

    // 3. The file plays: every frame disstab output decodes, in order.
    GstElement* player =
        launch("filesrc location=" + out_path + " ! qtdemux ! avdec_h264 name=dec ! fakesink");
    PadLog played;
    probe(player, "dec", "src", &played);
    BusResult pr;
    gst_element_set_state(player, GST_STATE_PLAYING);
    drain_bus(player, pr, 30 * GST_SECOND);
    gst_element_set_state(player, GST_STATE_NULL);
    gst_object_unref(player);
    check(pr.eos && pr.errors.empty(), "the file plays to its end",
          pr.errors.empty() ? "" : pr.errors[0]);
    check(played.pts.size() == n_out, "the file has every frame disstab output",
          std::to_string(played.pts.size()) + " decoded");
    check(strictly_increasing(played.pts, where), "the file's timestamps increase", where);
    std::remove(out_path.c_str());

    std::printf("%s\n", failures ? "FAILED" : "PASSED");
    return failures ? 1 : 0;
}
