/* The C rows of bench/callgrind.sh: calls one kernel N times on the benchmark states
 * (inputs.h, from `cargo run -p rps3-bench --example c_inputs`). The kernel is compiled in
 * its own translation unit with the same -O3 as the criterion rows, so it is not inlined and
 * callgrind can count it with --toggle-collect=<kernel function>.
 *
 *   driver inverse|forward|linearize N   (built with -DGENERATED, -DGENERATED_PREPARED,
 *                                        -DCASADI or -DCASADI_STRUCTURED; linearize: GENERATED)
 *
 * GENERATED_PREPARED: the parameter-hoisted kernels, rps3_kernel_<name>_prepare once before the
 * loop, rps3_kernel_<name>_prepared per evaluation (the row counts the latter).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "inputs.h"

#if defined(GENERATED_PREPARED)
#include "rps3_kernels.h"
static double pre_inverse[RPS3_KERNEL_INVERSE_PREPARE_PRE_LEN], pre_forward[RPS3_KERNEL_FORWARD_PREPARE_PRE_LEN];
static void prepare(const double *p) {
    rps3_kernel_inverse_prepare(p, pre_inverse);
    rps3_kernel_forward_prepare(p, pre_forward);
}
static void inverse(const double *p, const double *s, double *out) {
    rps3_kernel_inverse_prepared(p, pre_inverse, s, out);
}
static void forward(const double *p, const double *q, const double *qd, const double *f, double *out) {
    rps3_kernel_forward_prepared(p, pre_forward, q, qd, f, out);
}
#elif defined(GENERATED)
#include "rps3_kernels.h"
static void prepare(const double *p) { (void)p; }
static void inverse(const double *p, const double *s, double *out) { rps3_kernel_inverse(p, s, out); }
static void forward(const double *p, const double *q, const double *qd, const double *f, double *out) {
    rps3_kernel_forward(p, q, qd, f, out);
}
#define HAVE_LINEARIZE 1
static void linearize(const double *p, const double *q, const double *qd, const double *f, double *out) {
    rps3_kernel_linearize(p, q, qd, f, out);
}
#elif defined(CASADI) || defined(CASADI_STRUCTURED)
static void prepare(const double *p) { (void)p; }
/* The two CasADi formulations have the same interface under two prefixes. */
#if defined(CASADI)
#include "casadi_peer.h"
#define PEER(suffix) casadi_##suffix
#else
#include "casadi_structured.h"
#define PEER(suffix) casadi_structured_##suffix
#endif
static void inverse(const double *p, const double *s, double *out) {
    const double *arg[PEER(inverse_SZ_ARG)] = {p, s};
    double *res[PEER(inverse_SZ_RES)] = {out};
    casadi_int iw[PEER(inverse_SZ_IW) + 1];
    double w[PEER(inverse_SZ_W) + 1];
    PEER(inverse)(arg, res, iw, w, 0);
}
static void forward(const double *p, const double *q, const double *qd, const double *f, double *out) {
    const double *arg[PEER(forward_SZ_ARG)] = {p, q, qd, f};
    double *res[PEER(forward_SZ_RES)] = {out};
    casadi_int iw[PEER(forward_SZ_IW) + 1];
    double w[PEER(forward_SZ_W) + 1];
    PEER(forward)(arg, res, iw, w, 0);
}
#else
#error "define GENERATED, GENERATED_PREPARED, CASADI or CASADI_STRUCTURED"
#endif
#ifndef HAVE_LINEARIZE
#define HAVE_LINEARIZE 0
static void linearize(const double *p, const double *q, const double *qd, const double *f, double *out) {
    (void)p, (void)q, (void)qd, (void)f, (void)out;
}
#endif

int main(int argc, char **argv) {
    char *end = NULL;
    long n = argc == 3 ? strtol(argv[2], &end, 10) : -1;
    int lin = argc == 3 && strcmp(argv[1], "linearize") == 0;
    if (argc != 3 || *end != '\0' || n < 0 || (strcmp(argv[1], "inverse") && strcmp(argv[1], "forward") && !lin)
        || (lin && !HAVE_LINEARIZE)) {
        fprintf(stderr, "usage: %s inverse|forward%s N\n", argv[0], HAVE_LINEARIZE ? "|linearize" : "");
        return 2;
    }
    int inv = strcmp(argv[1], "inverse") == 0;
    double out[62], sum = 0.0;
    prepare(PARAMS);
    for (long k = 0; k < n; k++) {
        const double *s = STATES[k % N_STATES];
        if (inv) {
            inverse(PARAMS, s, out);
        } else if (lin) {
            linearize(PARAMS, s, s + 3, FORCE, out);
        } else {
            forward(PARAMS, s, s + 3, FORCE, out);
        }
        sum += out[0];
    }
    /* Printing the sum keeps the calls observable. */
    printf("%e\n", sum);
    return 0;
}
