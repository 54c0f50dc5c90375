/* The QP (17)/(29) through the native C API: the exact solver, Clarabel per call and Clarabel
 * updated agree on a grid of instances (CBF row active, inactive and absent, CLF slack used);
 * an infeasible instance reports status 1; every bad argument is refused. Exits 0 when all
 * checks hold. */
#include <math.h>
#include <stdio.h>

#include "check.h"
#include "dobscc.h"


int main(void) {
    const double scale = 1650.0 * 9.81;
    DobsccQpSolver *s[3] = {NULL, NULL, NULL};
    for (int k = 0; k < 3; k++) {
        CHECK(dobscc_qp_solver_new(k, scale, 1e-10, &s[k]) == DOBSCC_OK && s[k] != NULL,
              "solver %d created", k);
    }
    int solved = 0;
    for (int i = 0; i < 40; i++) {
        DobsccQp qp = {1.0 / (scale * scale), 500.0 * i - 8000.0, 2.0, -1.0, -3000.0 + 150.0 * i,
                       0.004, -0.5 + 0.05 * i, -16000.0, 5000.0};
        if (i % 5 == 0) qp.cbf_b = -INFINITY; /* no CBF row */
        double u[3], d[3];
        int st[3];
        for (int k = 0; k < 3; k++) {
            CHECK(dobscc_qp_solve(s[k], &qp, &u[k], &d[k], &st[k]) == DOBSCC_OK, "solve %d/%d", i, k);
        }
        CHECK(st[0] == 0, "instance %d solved exactly", i);
        for (int k = 1; k < 3; k++) {
            CHECK(st[k] == 0 && fabs(u[k] - u[0]) < 1e-3, "instance %d: solver %d u %g vs exact %g", i,
                  k, u[k], u[0]);
        }
        solved += st[0] == 0;
    }
    /* u <= 100 from the CBF row and u >= 200 from the bounds: infeasible. */
    DobsccQp bad = {1e-8, 0.0, 1.0, -1.0, -100.0, 0.0, 1.0, 200.0, 300.0};
    double u, d;
    int st = -1;
    CHECK(dobscc_qp_solve(s[0], &bad, &u, &d, &st) == DOBSCC_OK && st == 1 && isnan(u),
          "infeasible reported (status %d, u %g)", st, u);
    bad.cbf_b = NAN;
    CHECK(dobscc_qp_solve(s[0], &bad, &u, &d, &st) == DOBSCC_INVALID_INPUT, "NaN refused");
    bad.cbf_b = 0.0;
    bad.u_lo = 400.0;
    CHECK(dobscc_qp_solve(s[0], &bad, &u, &d, &st) == DOBSCC_INVALID_INPUT, "u_lo > u_hi refused");
    CHECK(dobscc_qp_solve(NULL, &bad, &u, &d, &st) == DOBSCC_NULL_POINTER, "NULL solver refused");
    CHECK(dobscc_qp_solve(s[0], NULL, &u, &d, &st) == DOBSCC_NULL_POINTER, "NULL QP refused");
    DobsccQpSolver *none = NULL;
    CHECK(dobscc_qp_solver_new(7, scale, 1e-10, &none) == DOBSCC_INVALID_PARAMETER && none == NULL,
          "unknown kind refused");
    CHECK(dobscc_qp_solver_new(1, -1.0, 1e-10, &none) == DOBSCC_INVALID_PARAMETER, "scale refused");
    CHECK(dobscc_qp_solver_new(1, scale, 0.5, &none) == DOBSCC_INVALID_PARAMETER, "tolerance refused");
    CHECK(dobscc_qp_solver_new(1, scale, 1e-10, NULL) == DOBSCC_NULL_POINTER, "NULL out refused");
    for (int k = 0; k < 3; k++) dobscc_qp_solver_free(s[k]);
    dobscc_qp_solver_free(NULL);
    printf("%d instances solved by all three solvers, %d failures\n", solved, failures);
    return failures == 0 ? 0 : 1;
}
