/*
 * fmath.c: sine, cosine and atan2 in single precision (fmath.h).
 */
#include "fmath.h"

/* sin and cos of r in [-pi/4, pi/4]: Taylor polynomials to r^9 and r^10
 * (truncation below 4e-9 and 2e-8 there). */
static void sincos_kernel(float r, float *s, float *c)
{
    float r2 = r * r;
    *s = r * (1.0f + r2 * (-1.6666667e-1f +
                           r2 * (8.3333333e-3f + r2 * (-1.9841270e-4f + r2 * 2.7557319e-6f))));
    *c = 1.0f + r2 * (-0.5f + r2 * (4.1666667e-2f +
                                    r2 * (-1.3888889e-3f + r2 * (2.4801587e-5f + r2 * -2.7557319e-7f))));
}

void fsincos(float x, float *s, float *c)
{
    /* x = k pi/2 + r, pi/2 split in three (Cody and Waite, cephes' constants:
     * the first two have short mantissas, so k times them is exact). */
    float kf = x * 0.63661977236758134f; /* 2 / pi */
    int32_t k = (int32_t)(kf + (kf >= 0.0f ? 0.5f : -0.5f));
    float fk = (float)k;
    float r = x - fk * 1.5703125f;
    r -= fk * 4.837512969970703125e-4f;
    r -= fk * 7.54978995489188216e-8f;
    float sr, cr;
    sincos_kernel(r, &sr, &cr);
    switch ((uint32_t)k & 3u) {
    case 0:
        *s = sr;
        *c = cr;
        break;
    case 1:
        *s = cr;
        *c = -sr;
        break;
    case 2:
        *s = -sr;
        *c = -cr;
        break;
    default:
        *s = -cr;
        *c = sr;
        break;
    }
}

/* atan(a) for a in [0, 1]: reduced to |t| <= tan(pi/8) by
 * atan(a) = pi/4 + atan((a - 1) / (a + 1)) above tan(pi/8), then the
 * Taylor series to t^15 (truncation below 2e-8). */
static float atan_unit(float a)
{
    float base = 0.0f, t = a;
    if (a > 0.41421356f) {
        base = 0.78539816339744831f;
        t = (a - 1.0f) / (a + 1.0f);
    }
    float t2 = t * t;
    float p = -1.0f / 15.0f;
    p = 1.0f / 13.0f + t2 * p;
    p = -1.0f / 11.0f + t2 * p;
    p = 1.0f / 9.0f + t2 * p;
    p = -1.0f / 7.0f + t2 * p;
    p = 1.0f / 5.0f + t2 * p;
    p = -1.0f / 3.0f + t2 * p;
    p = 1.0f + t2 * p;
    return base + t * p;
}

float fatan2(float y, float x)
{
    float ax = fabs_f(x), ay = fabs_f(y);
    float hi = ax > ay ? ax : ay, lo = ax > ay ? ay : ax;
    if (hi == 0.0f)
        return 0.0f;
    float r = atan_unit(lo / hi);
    if (ay > ax)
        r = 1.57079632679489662f - r;
    if (x < 0.0f)
        r = PI_F - r;
    return y < 0.0f ? -r : r;
}
