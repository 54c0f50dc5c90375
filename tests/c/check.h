/* The C test programs' check: prints the failed condition's message and counts it; a program
 * exits 0 only when `failures` is 0. */
#ifndef DOBSCC_TEST_CHECK_H
#define DOBSCC_TEST_CHECK_H

#include <stdio.h>

static int failures = 0;
#define CHECK(cond, ...)                           \
    do {                                           \
        if (!(cond)) {                             \
            fprintf(stderr, "FAIL: " __VA_ARGS__); \
            fprintf(stderr, "\n");                 \
            failures++;                            \
        }                                          \
    } while (0)

/* One classical Runge-Kutta step of a two-state plant x' = rhs(t, x, u) with u held. */
typedef void (*plant_rhs)(double t, const double x[2], double u, double dx[2]);
static inline void rk4_step2(plant_rhs rhs, double t, double x[2], double u, double hs) {
    double k1[2], k2[2], k3[2], k4[2], y[2];
    rhs(t, x, u, k1);
    for (int j = 0; j < 2; j++) y[j] = x[j] + 0.5 * hs * k1[j];
    rhs(t + 0.5 * hs, y, u, k2);
    for (int j = 0; j < 2; j++) y[j] = x[j] + 0.5 * hs * k2[j];
    rhs(t + 0.5 * hs, y, u, k3);
    for (int j = 0; j < 2; j++) y[j] = x[j] + hs * k3[j];
    rhs(t + hs, y, u, k4);
    for (int j = 0; j < 2; j++) x[j] += hs / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
}

#endif
