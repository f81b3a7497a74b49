/* Measures fmu_src/portable_math.h against the C library's long-double
 * functions (x87 extended precision here: 11 more bits than double) over
 * 2,000,000 points of each function's domain, and checks the edge cases.
 * Prints "NAME MAX_ULPS" per function, then "edge ok" or the failed case. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "portable_math.h"

/* |a - b| in units in the last place of b, b the reference rounded to double. */
static double ulps(double a, long double ref)
{
    const double b = (double)ref;
    if (a == b) return 0.0;
    return fabs(a - b) / (nextafter(fabs(b), INFINITY) - fabs(b));
}

static double uniform(void) { return (double)rand() / RAND_MAX; }

int main(void)
{
    double worst[6] = {0};
    srand(1);
    for (int i = 0; i < 2000000; i++) {
        const double x = uniform() * PM_PIO2_HI;
        double s, c;
        pm_sincos_quadrant(x, &s, &c);
        worst[0] = fmax(worst[0], ulps(s, sinl(x)));
        worst[1] = fmax(worst[1], ulps(c, cosl(x)));
        worst[2] = fmax(worst[2], ulps(pm_tan_quadrant(x), tanl(x)));
        /* atan over tangents of the whole (-pi/2, pi/2), and small arguments */
        const double y = tan(uniform() * 3.1 - 1.55) * (i % 3 == 0 ? 1e-3 : 1.0);
        worst[3] = fmax(worst[3], ulps(pm_atan(y), atanl(y)));
        const double z = exp((uniform() - 0.5) * 60.0);
        worst[4] = fmax(worst[4], ulps(pm_fifth_root(z), powl(z, 0.2L)));
        worst[5] = fmax(worst[5], ulps(1.0 / pm_fifth_root(z), powl(z, -0.2L)));
    }
    const char *names[6] = {"sin", "cos", "tan", "atan", "fifth_root", "inverse_fifth_root"};
    for (int i = 0; i < 6; i++) printf("%s %.3f\n", names[i], worst[i]);

    struct { const char *what; double got, want; } edge[] = {
        {"atan(inf)", pm_atan(INFINITY), PM_PIO2_HI},
        {"atan(-inf)", pm_atan(-INFINITY), -PM_PIO2_HI},
        {"atan(1)", pm_atan(1.0), 0.7853981633974483},
        {"atan(0)", pm_atan(0.0), 0.0},
        {"fifth_root(0)", pm_fifth_root(0.0), 0.0},
        {"fifth_root(inf)", pm_fifth_root(INFINITY), INFINITY},
        {"fifth_root(32)", pm_fifth_root(32.0), 2.0},
        {"fifth_root(2^-1070)", pm_fifth_root(ldexp(1.0, -1070)), ldexp(1.0, -214)},
        {"fifth_root(1e-5)", pm_fifth_root(1e-5), 0.1},
    };
    for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++)
        if (!(edge[i].got == edge[i].want || ulps(edge[i].got, edge[i].want) <= 1.0)) {
            printf("edge %s = %.17g, not %.17g\n", edge[i].what, edge[i].got, edge[i].want);
            return 1;
        }
    if (!isnan(pm_atan(NAN)) || !signbit(pm_atan(-0.0))) {
        printf("edge atan(nan) or atan(-0)\n");
        return 1;
    }
    printf("edge ok\n");
    return 0;
}
