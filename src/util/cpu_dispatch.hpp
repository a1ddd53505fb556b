// DISSTAB_AVX2_CLONES: compile a function twice, for AVX2 and for the
// baseline, and pick one at load time (GCC/clang function multi-versioning,
// an ifunc). The clones give the same results; only speed differs.
//
// Not in a ThreadSanitizer build: the ifunc resolver is instrumented like
// any function, and in an executable that links the core statically it runs
// during relocation, before the TSan runtime is initialised, and crashes.
// TSan builds use the baseline clone.
#pragma once

#include "util/sanitizers.hpp"

#ifdef DISSTAB_TSAN
#define DISSTAB_AVX2_CLONES
#else
#define DISSTAB_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#endif
