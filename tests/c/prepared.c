/* prepared.c: the ABI 0.1 additions from C (C89: the header's oldest mode), linked against
 * the static and the shared librps3 by tests/tests/c_prepared.rs:
 * rps3_version_check, rps3_prepare and the rps3_prepared_* functions (the same results as the
 * rps3_params functions, bit for bit; a struct not filled by rps3_prepare refused),
 * rps3_mass_and_bias (F = M qdd + h), the forward batch, the batches with a status per row,
 * rps3_params_to_flat, and messages that report their whole length.
 * Prints "prepared: N checks, 0 failures" last; exits 1 on any failure. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rps3.h"

static int checks, failures;

static void check(int ok, const char *what) {
    ++checks;
    if (!ok) {
        ++failures;
        printf("FAILED: %s\n", what);
    }
}

#define N_ROWS 40

int main(void) {
    rps3_params p, bad, back;
    rps3_prepared pp, copy, zero;
    double states[N_ROWS * RPS3_STATE_LEN], forces[N_ROWS * RPS3_N_DOF], forces2[N_ROWS * RPS3_N_DOF];
    double fstates[N_ROWS * RPS3_FORWARD_STATE_LEN], qdd[N_ROWS * RPS3_N_DOF], qdd2[N_ROWS * RPS3_N_DOF];
    double flat[RPS3_N_PARAMS_ALL], m[9], h[3], f[3], f2[3];
    int row_status[N_ROWS], row_status2[N_ROWS];
    char err[64];
    size_t needed = 0, first_failed = 99;
    int i, j, status, n_bad = 0;

    check(rps3_version_check(RPS3_VERSION_MAJOR, RPS3_VERSION_MINOR) == RPS3_OK, "version check");
    check(rps3_version_check(RPS3_VERSION_MAJOR + 1, 0) == RPS3_ERR_VERSION, "another ABI");
    check(rps3_abi_version() == RPS3_VERSION_MAJOR, "ABI version");

    check(rps3_params_paper(&p) == RPS3_OK, "paper");
    check(rps3_prepare(&p, &pp, err, sizeof err, &needed) == RPS3_OK && needed == 0 && err[0] == 0,
          "prepare");
    check(rps3_prepared_params(&pp, &back) == RPS3_OK && memcmp(&back, &p, sizeof p) == 0,
          "prepared params");
    check(rps3_params_to_flat(&p, flat) == RPS3_OK && flat[3] == 1821.55 &&
              flat[RPS3_N_PARAMS] == 0.30 && flat[RPS3_N_PARAMS_ALL - 1] == 0.05,
          "flat form");

    /* The paper trajectory, every tenth row outside the workspace (z = 0.05 m). */
    for (i = 0; i < N_ROWS; ++i) {
        double t = 0.1 * i, *s = states + RPS3_STATE_LEN * i;
        s[0] = (i % 10 == 7) ? 0.05 : 0.516;
        s[1] = 0.03 * sin(t);
        s[2] = 0.03 * cos(t);
        s[3] = 0.0;
        s[4] = 0.03 * cos(t);
        s[5] = -0.03 * sin(t);
        s[6] = 0.0;
        s[7] = -0.03 * sin(t);
        s[8] = -0.03 * cos(t);
        for (j = 0; j < RPS3_FORWARD_STATE_LEN; ++j) {
            fstates[RPS3_FORWARD_STATE_LEN * i + j] = s[j];
        }
        n_bad += i % 10 == 7;
    }

    status = rps3_prepared_inverse_dynamics_batch(&pp, N_ROWS, states, forces, row_status);
    check(status == RPS3_ERR_WORKSPACE, "status batch returns the first failure");
    status = rps3_inverse_dynamics_batch_status(&p, N_ROWS, states, forces2, row_status2);
    check(status == RPS3_ERR_WORKSPACE, "status batch (params)");
    for (i = 0; i < N_ROWS; ++i) {
        const double *s = states + RPS3_STATE_LEN * i;
        int single = rps3_inverse_dynamics(&p, s, s + 3, s + 6, f);
        int prepared = rps3_prepared_inverse_dynamics(&pp, s, s + 3, s + 6, f2);
        check(single == prepared && row_status[i] == single && row_status2[i] == single,
              "row status = single call");
        if (single == RPS3_OK) {
            check(memcmp(f, f2, sizeof f) == 0, "prepared = params, bit for bit");
            check(memcmp(f, forces + 3 * i, sizeof f) == 0, "batch row = single call");
            check(memcmp(f, forces2 + 3 * i, sizeof f) == 0, "batch row (params) = single call");
            /* F = M qdd + h */
            check(rps3_prepared_mass_and_bias(&pp, s, s + 3, m, h) == RPS3_OK, "M, h");
            for (j = 0; j < 3; ++j) {
                double fj = m[3 * j] * s[6] + m[3 * j + 1] * s[7] + m[3 * j + 2] * s[8] + h[j];
                check(fabs(fj - f[j]) <= 1e-9 * 1e4, "F = M qdd + h");
            }
        } else {
            check(single == RPS3_ERR_WORKSPACE && forces[3 * i] != forces[3 * i], "NaN row");
        }
    }

    /* Forward: the forces of the inverse dynamics give back qdd. */
    for (i = 0; i < 3 * N_ROWS; ++i) {
        if (forces[i] != forces[i]) {
            forces[i] = 8000.0;
        }
    }
    status = rps3_prepared_forward_dynamics_batch(&pp, N_ROWS, fstates, forces, qdd, row_status);
    check(status == RPS3_ERR_WORKSPACE, "forward status batch");
    status = rps3_forward_dynamics_batch(&p, N_ROWS, fstates, forces, qdd2, &first_failed);
    check(status == RPS3_ERR_WORKSPACE && first_failed == 7, "forward batch stops at row 7");
    for (i = 0; i < 7; ++i) {
        const double *s = states + RPS3_STATE_LEN * i;
        check(memcmp(qdd + 3 * i, qdd2 + 3 * i, 3 * sizeof(double)) == 0, "forward batches agree");
        for (j = 0; j < 3; ++j) {
            check(fabs(qdd[3 * i + j] - s[6 + j]) <= 1e-9, "forward(inverse) = qdd");
        }
    }

    /* A struct rps3_prepare did not fill, or an edited one. */
    memset(&zero, 0, sizeof zero);
    check(rps3_prepared_inverse_dynamics(&zero, states, states + 3, states + 6, f) ==
              RPS3_ERR_NOT_PREPARED,
          "zeroed struct refused");
    copy = pp;
    check(rps3_prepared_inverse_dynamics(&copy, states, states + 3, states + 6, f) == RPS3_OK,
          "a copy works");
    copy.opaque[6] += 1.0;
    check(rps3_prepared_inverse_dynamics(&copy, states, states + 3, states + 6, f) ==
              RPS3_ERR_NOT_PREPARED,
          "edited struct refused");

    /* Messages report their whole length, as snprintf does. */
    bad = p;
    bad.platform.mass = -1.0;
    status = rps3_prepare(&bad, &copy, err, 8, &needed);
    check(status == RPS3_ERR_INVALID_PARAMS && strlen(err) == 7 && needed > 20, "length of a cut message");
    status = rps3_params_validate_ex(&bad, err, sizeof err, &needed);
    check(status == RPS3_ERR_INVALID_PARAMS && strstr(err, "platform.mass") != NULL, "validate_ex");
    check(strcmp(rps3_status_string(RPS3_ERR_NOT_PREPARED), "unknown rps3 status code") != 0,
          "the new codes are described");

    printf("prepared: %d checks, %d failures (%d rows outside the workspace)\n", checks, failures,
           n_bad);
    return failures == 0 ? 0 : 1;
}
