#include "core/float_env.h"

#if defined(__SSE2__)
#include <xmmintrin.h>
#endif

namespace {
#if defined(__SSE2__)
constexpr uint32_t kFlushToZero = 0x8000;       // MXCSR.FTZ
constexpr uint32_t kDenormalsAreZero = 0x0040;  // MXCSR.DAZ
#endif
}  // namespace

FloatEnv float_env_get() {
#if defined(__SSE2__)
    return _mm_getcsr();
#else
    return 0;
#endif
}

void float_env_set(FloatEnv env) {
#if defined(__SSE2__)
    _mm_setcsr(env);
#else
    (void)env;
#endif
}

void set_flush_denormals(bool on) {
#if defined(__SSE2__)
    const uint32_t bits = kFlushToZero | kDenormalsAreZero;
    _mm_setcsr(on ? (_mm_getcsr() | bits) : (_mm_getcsr() & ~bits));
#else
    (void)on;
#endif
}
