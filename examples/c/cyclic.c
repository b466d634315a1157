/* cyclic.c: librps3 in a PLC-style cyclic task.
 *
 * Initialization (may allocate, read files, take its time): check that the loaded library
 * serves this header, get the robot (the paper's, built in, or a parameter file), and
 * validate it once into a caller-owned rps3_prepared. The cyclic part (here 2,000 cycles of
 * 1 ms along the paper trajectory) then calls only rps3_prepared_* functions: no allocation,
 * no parameter re-check, no global state, a status for every call. A state outside the
 * workspace limits is refused with RPS3_ERR_WORKSPACE and the task keeps its last valid
 * forces (here: it counts the refusals).
 *
 * Build from the distribution folder (see the README):
 *   cc -std=c89 share/rps3/examples/c/cyclic.c $(pkg-config --cflags --libs rps3) -lm -o cyclic
 * Run:
 *   ./cyclic [params.toml]
 */
#include <math.h>
#include <stdio.h>

#include "rps3.h"

#define CYCLES 2000
#define PERIOD 0.001 /* s */

int main(int argc, char **argv) {
    rps3_params params;
    rps3_prepared robot; /* caller-owned: no allocation inside the library */
    char err[512];
    size_t needed = 0;
    double force[RPS3_N_DOF] = {0.0, 0.0, 0.0}, peak[RPS3_N_DOF] = {0.0, 0.0, 0.0};
    int k, i, status, refused = 0;

    /* --- initialization --- */
    if (rps3_version_check(RPS3_VERSION_MAJOR, RPS3_VERSION_MINOR) != RPS3_OK) {
        fprintf(stderr, "librps3 %s does not serve header %d.%d\n", rps3_version(),
                RPS3_VERSION_MAJOR, RPS3_VERSION_MINOR);
        return 1;
    }
    status = argc > 1 ? rps3_params_load(argv[1], &params, err, sizeof err)
                      : rps3_params_paper(&params);
    if (status == RPS3_OK) {
        status = rps3_prepare(&params, &robot, err, sizeof err, &needed);
    }
    if (status != RPS3_OK) {
        fprintf(stderr, "error %d (%s): %s%s\n", status, rps3_status_string(status), err,
                needed >= sizeof err ? " [message cut]" : "");
        return 1;
    }

    /* --- the cyclic task: one call per cycle --- */
    for (k = 0; k < CYCLES; ++k) {
        double t = k * PERIOD;
        double q[3], qd[3], qdd[3];
        q[0] = 0.516;
        q[1] = 0.03 * sin(t);
        q[2] = 0.03 * cos(t);
        qd[0] = 0.0;
        qd[1] = 0.03 * cos(t);
        qd[2] = -0.03 * sin(t);
        qdd[0] = 0.0;
        qdd[1] = -0.03 * sin(t);
        qdd[2] = -0.03 * cos(t);
        status = rps3_prepared_inverse_dynamics(&robot, q, qd, qdd, force);
        if (status != RPS3_OK) {
            ++refused; /* keep the last valid forces */
            continue;
        }
        for (i = 0; i < RPS3_N_DOF; ++i) {
            if (fabs(force[i]) > fabs(peak[i])) {
                peak[i] = force[i];
            }
        }
    }
    printf("librps3 %s (ABI %d): %d cycles of %g s, %d refused\n", rps3_version(),
           rps3_abi_version(), CYCLES, PERIOD, refused);
    printf("F1 = %.9f N\nF2 = %.9f N\nF3 = %.9f N\n", force[0], force[1], force[2]);
    printf("peak |F|: %.3f %.3f %.3f N\n", peak[0], peak[1], peak[2]);
    return refused == 0 ? 0 : 2;
}
