// GstPreset (issue 15): the element implements the interface with
// GStreamer's own keyfile implementation, and the shipped presets
// (gst/presets/GstDisstab.prs, found through GST_PRESET_PATH here, through
// the installed datadir in a package) load. Every key of every preset must
// be a writable property of the element (GStreamer skips unknown keys
// silently, so a renamed property would otherwise turn a preset into a
// no-op unnoticed), every preset names the same properties (loading one
// after another leaves nothing of the first behind), and loading one sets
// exactly the values the file gives.

#include <set>
#include <string>

#include <gst/check/gstcheck.h>

namespace {

const char* const kPresets[] = {"live", "balanced", "steadiest"};

GKeyFile* presets_file() {
    GKeyFile* kf = g_key_file_new();
    GError* err = nullptr;
    fail_unless(g_key_file_load_from_file(kf, DISSTAB_PRESETS_FILE, G_KEY_FILE_NONE, &err), "%s",
                err ? err->message : "");
    return kf;
}

std::set<std::string> property_keys(GKeyFile* kf, const char* group) {
    std::set<std::string> keys;
    gchar** names = g_key_file_get_keys(kf, group, nullptr, nullptr);
    fail_unless(names != nullptr, "preset %s is not in the file", group);
    for (gchar** k = names; *k; ++k)
        if (!g_str_has_prefix(*k, "_meta/")) keys.insert(*k);
    g_strfreev(names);
    return keys;
}

}  // namespace

GST_START_TEST(test_presets_listed) {
    GstElement* e = gst_element_factory_make("disstab", nullptr);
    fail_unless(e != nullptr);
    fail_unless(GST_IS_PRESET(e), "disstab does not implement GstPreset");
    gchar** names = gst_preset_get_preset_names(GST_PRESET(e));
    fail_unless(names != nullptr, "no presets found (GST_PRESET_PATH)");
    for (const char* p : kPresets) fail_unless(g_strv_contains(names, p), "preset %s missing", p);
    g_strfreev(names);
    gst_object_unref(e);
}
GST_END_TEST;

GST_START_TEST(test_presets_load_their_values) {
    GKeyFile* kf = presets_file();
    const std::set<std::string> first = property_keys(kf, kPresets[0]);
    fail_unless(!first.empty());
    for (const char* p : kPresets) {
        const std::set<std::string> keys = property_keys(kf, p);
        fail_unless(keys == first, "preset %s names other properties than %s", p, kPresets[0]);

        // not the preset's values to begin with, so that loading must change them
        GstElement* e = gst_element_factory_make("disstab", nullptr);
        g_object_set(e, "lookahead", 7u, "zoom-percent", 3.0, nullptr);
        gst_util_set_object_arg(G_OBJECT(e), "smoother", "moving-average");
        gst_util_set_object_arg(G_OBJECT(e), "border", "reflect");
        fail_unless(gst_preset_load_preset(GST_PRESET(e), p), "preset %s does not load", p);

        GstElement* expected = gst_element_factory_make("disstab", nullptr);
        for (const std::string& key : keys) {
            GParamSpec* spec = g_object_class_find_property(G_OBJECT_GET_CLASS(e), key.c_str());
            fail_unless(spec != nullptr, "preset %s: %s is not a property of disstab", p,
                        key.c_str());
            fail_unless((spec->flags & G_PARAM_WRITABLE) && !(spec->flags & G_PARAM_CONSTRUCT_ONLY),
                        "preset %s: %s is not writable", p, key.c_str());
            gchar* text = g_key_file_get_value(kf, p, key.c_str(), nullptr);
            gst_util_set_object_arg(G_OBJECT(expected), key.c_str(), text);
            GValue got = G_VALUE_INIT, want = G_VALUE_INIT;
            g_value_init(&got, spec->value_type);
            g_value_init(&want, spec->value_type);
            g_object_get_property(G_OBJECT(e), key.c_str(), &got);
            g_object_get_property(G_OBJECT(expected), key.c_str(), &want);
            fail_unless(g_param_values_cmp(spec, &got, &want) == 0,
                        "preset %s: %s is not %s after loading", p, key.c_str(), text);
            g_value_unset(&got);
            g_value_unset(&want);
            g_free(text);
        }
        gst_object_unref(expected);
        gst_object_unref(e);
    }
    g_key_file_unref(kf);
}
GST_END_TEST;

// Latency follows the preset: live holds nothing back, the others hold
// their look-ahead.
GST_START_TEST(test_presets_lookahead) {
    const guint expected[] = {0, 15, 30};
    for (guint i = 0; i < G_N_ELEMENTS(kPresets); ++i) {
        GstElement* e = gst_element_factory_make("disstab", nullptr);
        fail_unless(gst_preset_load_preset(GST_PRESET(e), kPresets[i]));
        guint lookahead = 99;
        g_object_get(e, "lookahead", &lookahead, nullptr);
        fail_unless_equals_int(lookahead, expected[i]);
        gst_object_unref(e);
    }
}
GST_END_TEST;

GST_START_TEST(test_unknown_preset) {
    GstElement* e = gst_element_factory_make("disstab", nullptr);
    fail_if(gst_preset_load_preset(GST_PRESET(e), "no-such-preset"));
    gst_object_unref(e);
}
GST_END_TEST;

static Suite* presets_suite(void) {
    Suite* s = suite_create("disstab-presets");
    TCase* tc = tcase_create("presets");
    suite_add_tcase(s, tc);
    tcase_add_test(tc, test_presets_listed);
    tcase_add_test(tc, test_presets_load_their_values);
    tcase_add_test(tc, test_presets_lookahead);
    tcase_add_test(tc, test_unknown_preset);
    return s;
}

GST_CHECK_MAIN(presets);
