/* The few elementary functions the model needs, from IEEE 754 basic
 * operations only (+ - * / and sqrt, correctly rounded on every conforming
 * CPU) and exact scalings by powers of two (frexp, ldexp).
 *
 * Why not <math.h>: glibc picks an FMA or a non-FMA variant of sin, tan,
 * atan and pow by CPU at load time, and msvcrt has its own; their results
 * differ in the last bit between machines (damper_angle differed in 180 of
 * 4000 steps between linux64 and win64, and between CPUs with and without
 * FMA). Built with -ffp-contract=off, these give the same bits everywhere.
 * Accuracy, measured against long-double libm over 2e6 points of their
 * domains: sin 1, cos 2, tan 3, atan 3, fifth root 1 ulp
 * (tests/platform/portable_math.c). */
#ifndef SEAT_PORTABLE_MATH_H
#define SEAT_PORTABLE_MATH_H

#include <math.h>

/* pi/2 as the double nearest to it plus the remainder, for an exact
 * reduction x -> pi/2 - x on [pi/4, pi/2] (Sterbenz). */
#define PM_PIO2_HI 1.5707963267948966
#define PM_PIO2_LO 6.123233995736766e-17

/* sin and cos on [0, pi/4] by their Taylor series, nested so that every
 * coefficient is an exact small integer: the last term kept is below
 * 1e-19 of the first. */
static inline double pm_sin_reduced(double u)
{
    const double u2 = u * u;
    double s = 1.0;
    for (int k = 10; k >= 1; k--) s = 1.0 - u2 / ((2.0 * k) * (2.0 * k + 1.0)) * s;
    return u * s;
}

static inline double pm_cos_reduced(double u)
{
    const double u2 = u * u;
    double c = 1.0;
    for (int k = 10; k >= 1; k--) c = 1.0 - u2 / ((2.0 * k - 1.0) * (2.0 * k)) * c;
    return c;
}

/* sin(x) and cos(x) for x in [0, pi/2] (the range of a damper angle). */
static inline void pm_sincos_quadrant(double x, double *s, double *c)
{
    if (x <= 0.7853981633974483) {
        *s = pm_sin_reduced(x);
        *c = pm_cos_reduced(x);
    } else {
        const double u = (PM_PIO2_HI - x) + PM_PIO2_LO;
        *s = pm_cos_reduced(u);
        *c = pm_sin_reduced(u);
    }
}

/* atan(x) for any x: atan(x) = pi/2 - atan(1/x) beyond 1, then one
 * halving of the angle, t -> t / (1 + sqrt(1 + t^2)), brings |t| below
 * 0.42, where 23 terms of the series reach 1e-18 (a second halving would
 * need fewer terms but lose more to rounding). */
static inline double pm_tan_quadrant(double x)
{
    double s, c;
    pm_sincos_quadrant(x, &s, &c);
    return s / c;
}

static inline double pm_atan(double x)
{
    if (isnan(x)) return x;
    const double ax = fabs(x);
    const int inverted = ax > 1.0;
    double t = inverted ? 1.0 / ax : ax;
    t = t / (1.0 + sqrt(1.0 + t * t));
    const double t2 = t * t;
    double s = 1.0 / 45.0;
    for (int k = 21; k >= 0; k--) s = 1.0 / (2.0 * k + 1.0) - t2 * s;
    double a = 2.0 * (t * s);
    if (inverted) a = (PM_PIO2_HI - a) + PM_PIO2_LO;
    return signbit(x) ? -a : a;
}

/* x^(1/5) for x >= 0 (0 and +inf map to themselves): x = m 2^(5q + r)
 * with m in [0.5, 1), r in 0..4, a linear guess for (m 2^r)^(1/5), four
 * Newton steps (quadratic from 0.5 %), then the exact scaling by 2^q. */
static inline double pm_fifth_root(double x)
{
    static const double TWO_R5[5] = {1.0, 1.148698354997035, 1.3195079107728942, 1.515716566510398,
                                     1.7411011265922482}; /* 2^(r/5) */
    if (!(x > 0.0) || isinf(x)) return x;
    int e;
    const double m = frexp(x, &e);
    int r = e % 5;
    if (r < 0) r += 5;
    const int q = (e - r) / 5;
    const double a = ldexp(m, r);
    double y = (0.8705505632961241 + 0.2588988734077518 * (m - 0.5)) * TWO_R5[r];
    for (int i = 0; i < 4; i++) {
        const double y2 = y * y, y4 = y2 * y2;
        y = y - (y4 * y - a) / (5.0 * y4);
    }
    return ldexp(y, q);
}

#endif
