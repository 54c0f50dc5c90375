/* The ACC closed loop through the native C API: the controller from libdobscc_fmu at its
 * defaults (braking-distance barrier, bias + harmonic disturbance model), a plant of its own (RK4
 * sub-steps), 20 s of the paper scenario with a road grade added. Exits 0 when the run is safe
 * between samples, certified from its first sample, settles behind the lead, keeps u in its
 * bounds, and every error path is refused. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "dobscc.h"

#define PI 3.14159265358979323846

static const double M = 1650.0, G = 9.81, F0 = 0.1, F1 = 5.0, F2 = 0.25, TH = 1.8, CD = 1.0;
static const double VL = 14.0, D0 = 2.0, A_LEAD = 9.0, D_MAX = 200.0, D_BIAS_MAX = 100.0;

static double disturbance(double t) { return 50.0 + 150.0 * cos(2.0 * PI * t + 1.0); }

/* The braking-distance barrier, b_e = c_d g - g (d_max + d_bias_max) / m. */
static double barrier(double v, double z) {
    double b_e = CD * G - G * (D_MAX + D_BIAS_MAX) / M;
    return z - D0 - TH * v - v * v / (2.0 * b_e) + VL * VL / (2.0 * A_LEAD);
}

static void rhs(double t, const double x[2], double u, double dx[2]) {
    double drag = F0 + F1 * x[0] + F2 * x[0] * x[0];
    dx[0] = (-drag + u + G * disturbance(t)) / M;
    dx[1] = VL - x[0];
}


static void error_paths(void) {
    char err[256] = {0};
    DobsccController *c = NULL;
    const char *bad_name[] = {"no_such_parameter"};
    const double one[] = {1.0};
    CHECK(dobscc_controller_new(bad_name, one, 1, &c, err, sizeof err) == DOBSCC_INVALID_PARAMETER,
          "unknown name refused");
    CHECK(c == NULL && strstr(err, "no_such_parameter") != NULL, "message names the parameter: %s", err);
    const char *beta[] = {"beta_c"};
    const double thirty[] = {30.0};
    CHECK(dobscc_controller_new(beta, thirty, 1, &c, err, sizeof err) == DOBSCC_INVALID_PARAMETER,
          "2 beta_e > beta_c enforced");
    const char *ts[] = {"T_s"};
    const double nan_value[] = {NAN};
    CHECK(dobscc_controller_new(ts, nan_value, 1, &c, err, sizeof err) == DOBSCC_INVALID_PARAMETER,
          "NaN parameter refused");
    CHECK(dobscc_controller_new(NULL, NULL, 0, NULL, err, sizeof err) == DOBSCC_NULL_POINTER, "NULL out");
    DobsccStepResult r;
    CHECK(dobscc_controller_step(NULL, 0.0, 20.0, 100.0, 14.0, &r) == DOBSCC_NULL_POINTER, "NULL controller");
    CHECK(dobscc_controller_new(NULL, NULL, 0, &c, NULL, 0) == DOBSCC_OK && c != NULL, "defaults build");
    CHECK(dobscc_controller_step(c, 0.0, NAN, 100.0, 14.0, &r) == DOBSCC_INVALID_INPUT, "NaN input refused");
    CHECK(strstr(dobscc_last_error(c), "is not finite") != NULL, "NaN named as such: %s",
          dobscc_last_error(c));
    CHECK(dobscc_controller_step(c, 0.0, 1e200, 100.0, 14.0, &r) == DOBSCC_INVALID_INPUT,
          "absurd speed refused");
    CHECK(strstr(dobscc_last_error(c), "outside its range") != NULL, "range named: %s",
          dobscc_last_error(c));
    CHECK(strlen(dobscc_last_error(c)) > 0, "error message available");
    CHECK(dobscc_controller_step(c, 0.0, 20.0, 100.0, 14.0, NULL) == DOBSCC_NULL_POINTER, "NULL result");
    CHECK(dobscc_controller_step(c, 0.0, 20.0, 100.0, 14.0, &r) == DOBSCC_OK, "first sample");
    CHECK(dobscc_controller_step(c, 0.0, 20.0, 100.0, 14.0, &r) == DOBSCC_INVALID_INPUT, "time must advance");
    CHECK(dobscc_controller_reset(c) == DOBSCC_OK, "reset");
    CHECK(dobscc_controller_step(c, 0.0, 20.0, 100.0, 14.0, &r) == DOBSCC_OK, "after reset");
    dobscc_controller_free(c);
    dobscc_controller_free(NULL);
}

int main(void) {
    error_paths();
    const char *names[] = {"mode", "T_s"};
    const double values[] = {2.0, 0.01};
    int certified = 1;
    char err[256] = {0};
    DobsccController *c = NULL;
    if (dobscc_controller_new(names, values, 2, &c, err, sizeof err) != DOBSCC_OK) {
        fprintf(stderr, "create failed: %s\n", err);
        return 1;
    }
    double u_max = 0.0, u_min = 0.0, ts = 0.0;
    CHECK(dobscc_controller_get_parameter(c, "c_a", &u_max) == DOBSCC_OK, "read c_a");
    CHECK(dobscc_controller_get_parameter(c, "T_s", &ts) == DOBSCC_OK && ts == 0.01, "read T_s");
    u_max *= M * G;
    u_min = -CD * M * G;
    double x[2] = {20.0, 100.0}; /* v, z */
    double h_min = barrier(x[0], x[1]);
    const int substeps = 20;
    for (int k = 0; k < 2000; k++) {
        double t = k * 0.01;
        DobsccStepResult r;
        if (dobscc_controller_step(c, t, x[0], x[1], VL, &r) != DOBSCC_OK) {
            fprintf(stderr, "step failed at t = %g: %s\n", t, dobscc_last_error(c));
            return 1;
        }
        CHECK(r.u >= u_min - 1e-9 && r.u <= u_max + 1e-9, "u = %g out of bounds at t = %g", r.u, t);
        CHECK(r.qp_status == 0 && r.psi >= 0.0, "certified input at t = %g", t);
        certified = certified && r.certified;
        double hs = 0.01 / substeps;
        for (int i = 0; i < substeps; i++) {
            rk4_step2(rhs, t + i * hs, x, r.u, hs);
            double h = barrier(x[0], x[1]);
            if (h < h_min) h_min = h;
        }
    }
    dobscc_controller_free(c);
    CHECK(h_min >= 0.0, "safe between samples: min h = %g", h_min);
    CHECK(certified, "certified from the first sample");
    CHECK(fabs(x[0] - VL) < 0.3, "final v = %g approaches v_l", x[0]);
    printf("min h %.6f m, final v %.4f m/s, final z %.3f m, %d failures\n", h_min, x[0], x[1], failures);
    return failures == 0 ? 0 : 1;
}
