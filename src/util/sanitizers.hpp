// Which sanitizer this translation unit is built with, for the few places
// that must cooperate with one (util/cpu_dispatch.hpp).
#pragma once

// GCC defines __SANITIZE_THREAD__; clang answers __has_feature.
#if defined(__SANITIZE_THREAD__)
#define DISSTAB_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define DISSTAB_TSAN 1
#endif
#endif
