/* ThreadSanitizer annotations for GLib's GMutex and GCond, preloaded by
 * scripts/run-tsan.sh (docs/reliability.md).
 *
 * Why: on Linux, GLib builds GMutex and GCond on raw futexes and atomics
 * (gthread-posix.c, USE_NATIVE_MUTEX). Debian's GLib is not built with TSan,
 * so those operations are invisible to it, and every access guarded by
 * GST_OBJECT_LOCK (which guards all of disstab's properties) looks like a
 * data race. GRecMutex and GRWLock are built on pthread mutexes and rwlocks,
 * which TSan already intercepts, so only GMutex and GCond need help.
 *
 * How: LD_PRELOAD puts these definitions in front of libglib's, so every
 * call that goes through the PLT (from disstab, from GStreamer, from
 * GstHarness) reaches them. Each one calls the real GLib function and tells
 * TSan what it did with the __tsan_mutex_* annotations
 * (<sanitizer/tsan_interface.h>), so TSan sees a real mutex: happens-before
 * between unlock and lock, lock-order checking, "mutex M held" in reports.
 * Calls inside libglib itself bind directly (g_cond_wait calls its own
 * g_mutex_unlock and g_mutex_lock, no PLT), so the GCond wrappers annotate
 * the unlock and re-lock that g_cond_wait does inside. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <glib.h>
#include <sanitizer/tsan_interface.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*mutex_fn)(GMutex*);
typedef gboolean (*mutex_try_fn)(GMutex*);
typedef void (*cond_wait_fn)(GCond*, GMutex*);
typedef gboolean (*cond_wait_until_fn)(GCond*, GMutex*, gint64);

/* The GLib function after this library, looked up at first use: GLib and
 * GObject lock mutexes in their own constructors, before a constructor of
 * this library could run. Atomic, because the first calls may come from
 * several threads at once. */
static void* real(void** slot, const char* name) {
    void* fn = __atomic_load_n(slot, __ATOMIC_ACQUIRE);
    if (fn) return fn;
    fn = dlsym(RTLD_NEXT, name);
    if (!fn) {
        /* A host that opens GLib with RTLD_LOCAL (python3's gi module) keeps it
     * out of the global scope RTLD_NEXT searches; it is loaded, though, or
     * nothing could have called this. */
        void* glib = dlopen("libglib-2.0.so.0", RTLD_NOW | RTLD_NOLOAD);
        if (glib) fn = dlsym(glib, name);
    }
    if (!fn) {
        fprintf(stderr, "glib_mutex_annotations: %s not found after this library\n", name);
        abort();
    }
    __atomic_store_n(slot, fn, __ATOMIC_RELEASE);
    return fn;
}

#define REAL(type, name)           \
    ({                             \
        static void* slot;         \
        (type) real(&slot, #name); \
    })

/* No __tsan_mutex_create/destroy in g_mutex_init/clear: TSan creates a
 * mutex's state at its first lock (a GMutex may be zero-filled instead of
 * initialised anyway), and frees it with the memory. The two annotations
 * count as writes to the mutex, and GStreamer creates and clears most
 * mutexes in threads ordered only by its (uninstrumented) atomic reference
 * counts, so they would be reported against every lock from another
 * thread. */

void g_mutex_lock(GMutex* mutex) {
    __tsan_mutex_pre_lock(mutex, 0);
    REAL(mutex_fn, g_mutex_lock)(mutex);
    __tsan_mutex_post_lock(mutex, 0, 0);
}

gboolean g_mutex_trylock(GMutex* mutex) {
    __tsan_mutex_pre_lock(mutex, __tsan_mutex_try_lock);
    gboolean locked = REAL(mutex_try_fn, g_mutex_trylock)(mutex);
    __tsan_mutex_post_lock(mutex, locked ? __tsan_mutex_try_lock : __tsan_mutex_try_lock_failed, 0);
    return locked;
}

void g_mutex_unlock(GMutex* mutex) {
    __tsan_mutex_pre_unlock(mutex, 0);
    REAL(mutex_fn, g_mutex_unlock)(mutex);
    __tsan_mutex_post_unlock(mutex, 0);
}

/* g_cond_wait releases the mutex, sleeps, and takes it again. */
void g_cond_wait(GCond* cond, GMutex* mutex) {
    __tsan_mutex_pre_unlock(mutex, 0);
    __tsan_mutex_post_unlock(mutex, 0);
    REAL(cond_wait_fn, g_cond_wait)(cond, mutex);
    __tsan_mutex_pre_lock(mutex, 0);
    __tsan_mutex_post_lock(mutex, 0, 0);
}

gboolean g_cond_wait_until(GCond* cond, GMutex* mutex, gint64 end_time) {
    __tsan_mutex_pre_unlock(mutex, 0);
    __tsan_mutex_post_unlock(mutex, 0);
    gboolean signalled = REAL(cond_wait_until_fn, g_cond_wait_until)(cond, mutex, end_time);
    __tsan_mutex_pre_lock(mutex, 0);
    __tsan_mutex_post_lock(mutex, 0, 0);
    return signalled;
}
