/* example.c: the smallest complete use of librps3.
 *
 * Takes the paper's robot (built in), or loads the parameter file given as the argument (e.g.
 * params/paper.toml), computes the actuator forces at the first point of the paper
 * trajectory (t = 0: z = 0.516 m, beta = 0, gamma = 0.03 rad, moving), prints them, and shows
 * how to report an error (with the reason, from rps3_inverse_dynamics_explain).
 *
 * Build (see the README):
 *   cc -std=c99 example.c $(pkg-config --cflags --libs rps3) -o example
 * Run:
 *   ./example [params.toml]
 */
#include <stdio.h>

#include "rps3.h"

int main(int argc, char **argv) {
    const char *path = argc > 1 ? argv[1] : NULL;
    char err[512];
    rps3_params params;
    rps3_output out;
    /* The paper trajectory at t = 0: q = (z, beta, gamma), qd, qdd. */
    const double q[3] = {0.516, 0.0, 0.03};
    const double qd[3] = {0.0, 0.03, 0.0};
    const double qdd[3] = {0.0, 0.0, -0.03};
    int status;

    if (path) {
        status = rps3_params_load(path, &params, err, sizeof err);
    } else {
        status = rps3_params_paper(&params);
        err[0] = '\0';
    }
    if (status != RPS3_OK) {
        /* err names the file and, for a bad file, every wrong value with its key. */
        fprintf(stderr, "error %d (%s): %s\n", status, rps3_status_string(status), err);
        return 1;
    }

    status = rps3_inverse_dynamics_full(&params, q, qd, qdd, &out);
    if (status != RPS3_OK) {
        /* The explain function returns the same status and says why, e.g. for a state
         * outside the workspace limits (RPS3_ERR_WORKSPACE) which limit, the value and the
         * bound: "leg 2 length 0.027 m is below limits.leg_length min 0.3 m". */
        rps3_inverse_dynamics_explain(&params, q, qd, qdd, err, sizeof err);
        fprintf(stderr, "inverse dynamics failed: %s: %s\n", rps3_status_string(status), err);
        return 1;
    }
    printf("librps3 %s, parameters %s, t = 0 s\n", rps3_version(), path ? path : "of the paper");
    printf("F1 = %.9f N\nF2 = %.9f N\nF3 = %.9f N\n", out.force[0], out.force[1], out.force[2]);
    printf("leg lengths %.8f %.8f %.8f m, det JA = %.6f m^2\n", out.leg_len[0], out.leg_len[1],
           out.leg_len[2], out.det_ja);
    return 0;
}
