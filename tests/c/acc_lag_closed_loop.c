/* The ACC through a powertrain through the model-generic C API: dobscc_model_controller_new(
 * "acc_lag") with a 0.2 s dead time, a vehicle of its own (a 0.3 s lag, 1800 kg, the dead time
 * as a queue of commands, Euler at 1 ms with the lag exact), an emergency stop from 30 m/s.
 * Exits 0 when h >= 0 at every integration step, every sample is certified from the first
 * (h_cert >= 0), the cars stop at least 2 m apart, and a measured force beyond the saturation
 * is refused. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "dobscc.h"

int main(void) {
    char err[256] = {0};
    DobsccController *c = NULL;
    const char *names[] = {"input_delay", "v_d"};
    const double values[] = {0.2, 35.0};
    if (dobscc_model_controller_new("acc_lag", names, values, 2, &c, err, sizeof err) != DOBSCC_OK) {
        fprintf(stderr, "create failed: %s\n", err);
        return 1;
    }
    CHECK(dobscc_controller_input_count(c) == 5 && strcmp(dobscc_controller_input_name(c, 3), "F") == 0 &&
              strcmp(dobscc_controller_input_name(c, 4), "lead_changed") == 0,
          "five measurements: the force, then whether the lead changed");
    DobsccStepResult r;
    const double beyond[5] = {20.0, 100.0, 14.0, 1e5, 0.0};
    CHECK(dobscc_controller_sample(c, 0.0, beyond, 5, &r) != DOBSCC_OK &&
              strstr(dobscc_last_error(c), "saturation") != NULL,
          "a force beyond the saturation refused: %s", dobscc_last_error(c));
    const double m = 1800.0, g = 9.81, tau = 0.3, dt = 1e-3;
    const double b_e = g - g * 300.0 / 1500.0;
    double v = 30.0, z = 100.0, v_l = 30.0;
    double force = 0.1 + 5.0 * v + 0.25 * v * v;
    double queue[200];
    int delay_ticks = 200, head = 0;
    for (int i = 0; i < delay_ticks; i++) queue[i] = force;
    double u = force, min_h = INFINITY;
    int certified = 1;
    for (int tick = 0; tick < 25000; tick++) {
        double t = tick * dt;
        if (tick % 10 == 0) {
            const double y[5] = {v, z, v_l, force, 0.0};
            if (dobscc_controller_sample(c, t, y, 5, &r) != DOBSCC_OK) {
                fprintf(stderr, "sample failed at t = %g: %s\n", t, dobscc_last_error(c));
                return 1;
            }
            certified = certified && r.certified && r.qp_status == 0 && r.h_cert >= 0.0;
            u = r.u;
        }
        double target = queue[head];
        queue[head] = u;
        head = (head + 1) % delay_ticks;
        if (target > m * g) target = m * g;
        if (target < -m * g) target = -m * g;
        double drag = 0.1 + 5.0 * v + 0.25 * v * v;
        double a = (force - drag) / m;
        if (v <= 0.0 && a < 0.0) a = 0.0;
        force = target + (force - target) * exp(-dt / tau);
        z += (v_l - v) * dt;
        v = fmax(v + a * dt, 0.0);
        v_l = t >= 5.0 ? fmax(v_l - 9.0 * dt, 0.0) : v_l;
        /* The promise, its headway fading below v_fade = 10 m/s (the default). */
        double headway = v < 10.0 ? v * v / 10.0 : v;
        double h = z - 2.0 - 1.8 * headway - v * v / (2.0 * b_e) + v_l * v_l / 18.0;
        if (h < min_h) min_h = h;
    }
    CHECK(certified, "every sample certified");
    CHECK(min_h >= 0.0, "h >= 0 at every step: %g", min_h);
    CHECK(v <= 0.1 && z >= 2.0, "stopped %g m behind, at %g m/s", z, v);
    dobscc_controller_free(c);
    printf("acc_lag: min h %.4f m, stopped gap %.3f m, %d failures\n", min_h, z, failures);
    return failures == 0 ? 0 : 1;
}
