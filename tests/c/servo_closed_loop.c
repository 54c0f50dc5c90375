/* The servo joint through the model-generic C API: dobscc_model_controller_new("servo"), the
 * measurements as an array, a plant of its own (RK4 sub-steps), 5 s with the disturbance
 * 0.5 cos(4 pi t) N m. Exits 0 when theta stays below theta_max at every sub-step, the joint
 * settles within 2 % of the limit, every sample is certified, the output table reads back, and
 * the error paths are refused. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "dobscc.h"

#define PI 3.14159265358979323846

static const double J = 0.01, B = 0.1;

static void rhs(double t, const double x[2], double u, double dx[2]) {
    dx[0] = x[1];
    dx[1] = (u - B * x[1] + 0.5 * cos(4.0 * PI * t)) / J;
}


int main(void) {
    char err[256] = {0};
    DobsccController *c = NULL;
    CHECK(dobscc_model_controller_new("no_such_model", NULL, NULL, 0, &c, err, sizeof err) ==
              DOBSCC_INVALID_PARAMETER && c == NULL && strstr(err, "servo") != NULL,
          "unknown model refused with the list of models: %s", err);
    CHECK(dobscc_model_count() >= 2, "both models registered");
    int found = 0;
    for (size_t i = 0; i < dobscc_model_count(); i++) found |= strcmp(dobscc_model_name(i), "servo") == 0;
    CHECK(found && dobscc_model_name(dobscc_model_count()) == NULL, "model names");
    const char *names[] = {"theta_max", "T_s"};
    const double values[] = {1.0, 0.001};
    if (dobscc_model_controller_new("servo", names, values, 2, &c, err, sizeof err) != DOBSCC_OK) {
        fprintf(stderr, "create failed: %s\n", err);
        return 1;
    }
    CHECK(dobscc_controller_input_count(c) == 2 && strcmp(dobscc_controller_input_name(c, 0), "theta") == 0 &&
              strcmp(dobscc_controller_input_name(c, 1), "theta_dot") == 0 &&
              dobscc_controller_input_name(c, 2) == NULL,
          "measurement names");
    DobsccStepResult r;
    const double three[3] = {0.0, 0.0, 0.0};
    CHECK(dobscc_controller_sample(c, 0.0, three, 3, &r) == DOBSCC_INVALID_INPUT &&
              strstr(dobscc_last_error(c), "2") != NULL,
          "wrong measurement count refused: %s", dobscc_last_error(c));
    double outputs[32];
    CHECK(dobscc_controller_outputs(c, outputs, 32) == DOBSCC_INVALID_INPUT, "no outputs before a sample");
    double x[2] = {0.0, 0.0}, peak = 0.0;
    int certified = 1;
    const int substeps = 10;
    for (int k = 0; k < 5000; k++) {
        double t = k * 0.001;
        if (dobscc_controller_sample(c, t, x, 2, &r) != DOBSCC_OK) {
            fprintf(stderr, "sample failed at t = %g: %s\n", t, dobscc_last_error(c));
            return 1;
        }
        CHECK(fabs(r.u) <= 2.0 + 1e-9 && r.qp_status == 0, "u = %g certified at t = %g", r.u, t);
        certified = certified && r.certified;
        double hs = 0.001 / substeps;
        for (int i = 0; i < substeps; i++) {
            rk4_step2(rhs, t + i * hs, x, r.u, hs);
            if (x[0] > peak) peak = x[0];
        }
    }
    size_t n = dobscc_output_count();
    CHECK(n <= 32 && dobscc_controller_outputs(c, outputs, n) == DOBSCC_OK, "outputs read back");
    CHECK(strcmp(dobscc_output_name(0), "u") == 0 && outputs[0] == r.u, "output 0 is u");
    CHECK(dobscc_output_name(n) == NULL, "output names end");
    dobscc_controller_free(c);
    CHECK(peak <= 1.0, "theta <= theta_max between samples: peak %.6f", peak);
    CHECK(1.0 - x[0] < 0.02, "settles within 2 %% of the limit: theta %.6f", x[0]);
    CHECK(certified, "certified from the first sample");
    printf("peak %.6f rad, final %.6f rad, %d failures\n", peak, x[0], failures);
    return failures == 0 ? 0 : 1;
}
