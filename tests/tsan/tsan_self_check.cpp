// Does the ThreadSanitizer set-up see what it must? (scripts/run-tsan.sh)
//
// A clean TSan run means something only if TSan both sees the
// synchronisation disstab relies on (GMutex and GCond through
// glib_mutex_annotations.c; disstab::parallel_for on a stabilizer's
// WorkerPool, std::thread with std::mutex and std::condition_variable) and
// still reports a race where there is one.
// Each mode here is one such case; run-tsan.sh runs them all and expects a
// report (TSan's exit code) from exactly the racy ones.
//
//   tsan-self-check gmutex-guarded     two threads, a counter under a GMutex: clean
//   tsan-self-check grecmutex-guarded  the same under a GRecMutex (GST_PAD_STREAM_LOCK): clean
//   tsan-self-check gcond-handoff      data handed over with GMutex + GCond: clean
//   tsan-self-check unguarded          two threads, a counter, no lock: a race
//   tsan-self-check stripes-handoff    parallel_for on a WorkerPool reads the
//                                      caller's data, the caller reads the
//                                      stripes' output: clean
//   tsan-self-check stripes-race       every stripe writes one shared int: a race
//   tsan-self-check raw-stripes-handoff  stripes-handoff through cv::parallel_for_
//                                      (OpenCV's TBB workers, not built with
//                                      TSan): reported, one reason disstab's
//                                      loops do not run there

#include <glib.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "util/parallel_for.hpp"
#include "util/worker_pool.hpp"

namespace {

struct Shared {
    GMutex mutex;
    GRecMutex rec_mutex;
    bool recursive = false;
    GCond cond;
    bool ready = false;
    long counter = 0;
    std::vector<int> data;
    bool guarded = true;
};

gpointer bump(gpointer p) {
    auto* s = static_cast<Shared*>(p);
    for (int i = 0; i < 20000; ++i) {
        if (s->guarded && s->recursive) g_rec_mutex_lock(&s->rec_mutex);
        if (s->guarded && !s->recursive) g_mutex_lock(&s->mutex);
        ++s->counter;
        if (s->guarded && !s->recursive) g_mutex_unlock(&s->mutex);
        if (s->guarded && s->recursive) g_rec_mutex_unlock(&s->rec_mutex);
    }
    return nullptr;
}

int two_bumpers(bool guarded, bool recursive = false) {
    Shared s;
    g_mutex_init(&s.mutex);
    g_rec_mutex_init(&s.rec_mutex);
    s.guarded = guarded;
    s.recursive = recursive;
    GThread* a = g_thread_new("a", bump, &s);
    GThread* b = g_thread_new("b", bump, &s);
    g_thread_join(a);
    g_thread_join(b);
    g_rec_mutex_clear(&s.rec_mutex);
    g_mutex_clear(&s.mutex);
    std::printf("counter %ld\n", s.counter);
    return 0;
}

gpointer consume(gpointer p) {
    auto* s = static_cast<Shared*>(p);
    g_mutex_lock(&s->mutex);
    while (!s->ready) g_cond_wait(&s->cond, &s->mutex);
    g_mutex_unlock(&s->mutex);
    long sum = 0;
    for (int v : s->data) sum += v;  // written by the producer before it signalled
    s->data.assign(4, 0);
    return reinterpret_cast<gpointer>(sum);
}

int gcond_handoff() {
    Shared s;
    g_mutex_init(&s.mutex);
    g_cond_init(&s.cond);
    GThread* c = g_thread_new("consumer", consume, &s);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the consumer waits first
    s.data.assign(1000, 1);
    g_mutex_lock(&s.mutex);
    s.ready = true;
    g_cond_signal(&s.cond);
    g_mutex_unlock(&s.mutex);
    const long sum = long(reinterpret_cast<intptr_t>(g_thread_join(c)));
    g_cond_clear(&s.cond);
    g_mutex_clear(&s.mutex);
    std::printf("sum %ld\n", sum);
    return sum == 1000 ? 0 : 1;
}

int stripes(bool race, bool raw) {
    cv::setNumThreads(2);
    std::vector<int> in(64), out(64, 0);
    for (int i = 0; i < 64; ++i) in[std::size_t(i)] = i;
    int shared = 0;
    auto stripe = [&](const cv::Range& r) {
        // Long enough that both threads take stripes.
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        for (int i = r.start; i < r.end; ++i) {
            out[std::size_t(i)] = 2 * in[std::size_t(i)];
            if (race) shared += 1;
        }
    };
    if (raw) {
        cv::parallel_for_(cv::Range(0, 64), stripe, 16);
    } else {
        disstab::WorkerPool pool(2);
        const disstab::ScopedWorkerPool scope(&pool);
        disstab::parallel_for(cv::Range(0, 64), stripe, 16);
    }
    long sum = 0;
    for (int v : out) sum += v;
    std::printf("sum %ld shared %d\n", sum, shared);
    return sum == 2 * 63 * 64 / 2 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
    const char* mode = argc > 1 ? argv[1] : "";
    if (!std::strcmp(mode, "gmutex-guarded")) return two_bumpers(true);
    if (!std::strcmp(mode, "grecmutex-guarded")) return two_bumpers(true, true);
    if (!std::strcmp(mode, "unguarded")) return two_bumpers(false);
    if (!std::strcmp(mode, "gcond-handoff")) return gcond_handoff();
    if (!std::strcmp(mode, "stripes-handoff")) return stripes(false, false);
    if (!std::strcmp(mode, "stripes-race")) return stripes(true, false);
    if (!std::strcmp(mode, "raw-stripes-handoff")) return stripes(false, true);
    std::fprintf(stderr,
                 "usage: %s "
                 "gmutex-guarded|grecmutex-guarded|gcond-handoff|unguarded|stripes-handoff|stripes-"
                 "race|raw-stripes-handoff\n",
                 argv[0]);
    return 2;
}
