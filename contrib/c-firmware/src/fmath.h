/*
 * fmath.h: the single-precision functions the controller needs, without a
 * C library: square root on the FPU (VSQRT.F32), sine and cosine, atan2,
 * floor. Errors: sin/cos within 2e-7 absolute for |x| < 1e4, atan2 within
 * 3e-7 rad (plenty for a controller whose sensor resolution is 1e-4 rad).
 */
#ifndef FMATH_H
#define FMATH_H

#include <stdint.h>

#define PI_F 3.14159265358979323846f
#define TWO_PI_F 6.28318530717958647692f

static inline float fsqrt(float x)
{
    float r;
    __asm("vsqrt.f32 %0, %1" : "=t"(r) : "t"(x));
    return r;
}

static inline float fabs_f(float x) { return x < 0.0f ? -x : x; }

/* Largest integer <= x, for |x| < 2^31. */
static inline float ffloor(float x)
{
    float t = (float)(int32_t)x;
    return t > x ? t - 1.0f : t;
}

/* x - floor(x), in [0, 1). */
static inline float ffrac(float x)
{
    float f = x - ffloor(x);
    return f >= 1.0f ? 0.0f : f;
}

static inline int fisfinite(float x) { return x - x == 0.0f; }

/* sin(x) and cos(x). */
void fsincos(float x, float *s, float *c);
/* atan2(y, x) in (-pi, pi]; 0 for (0, 0). */
float fatan2(float y, float x);

#endif /* FMATH_H */
