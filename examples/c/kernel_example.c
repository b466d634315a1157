/* kernel_example.c: the standalone generated C kernel compiled straight into a program, with
 * no library: only rps3_kernels.h / rps3_kernels.c (from the distribution's c/ folder, or
 * generated/c in the repository) and <math.h>.
 *
 * Build:
 *   cc -std=c99 -O2 -Ic kernel_example.c c/rps3_kernels.c -lm -o kernel_example
 *
 * The kernel checks nothing: the caller owns the checks that librps3 does for you (finite
 * inputs and outputs, positive leg lengths, |det JA| >= 1e-6), as below.
 */
#include <math.h>
#include <stdio.h>

#include "rps3_kernels.h"

/* The paper's robot (params/paper.toml) in the flat layout documented in rps3_kernels.h. */
static const double PAPER[45] = {
    0.0,    0.0,    -9.81,                           /* gravity */
    1821.55,                                         /* platform.mass */
    3760.0, 0.0,    0.0,    0.0,   840.0, -1070.0,   /* platform.inertia, row-major ... */
    0.0,    -1070.0, 3027.0,                         /* ... */
    0.0,    0.0,    0.0,    0.0,   0.0,   0.0,       /* external force, torque */
    5.32,   0.17,   0.048,  0.0028,                  /* cylinder */
    2.52,   0.141,  0.02,   0.0004,                  /* piston */
    0.0,    -2.1,   1.336,  0.0,   -2.1,  1.25,      /* leg 1: base, platform */
    -0.208, 2.135,  0.03,   -0.208, 2.057, -0.056,   /* leg 2 */
    0.208,  2.135,  0.03,   0.208, 2.057, -0.056,    /* leg 3 */
};

int main(void) {
    /* The paper trajectory at t = 0: z, beta, gamma, then their rates and accelerations. */
    const double s[9] = {0.516, 0.0, 0.03, 0.0, 0.03, 0.0, 0.0, 0.0, -0.03};
    double out[17];
    int i;
    rps3_kernel_inverse(PAPER, s, out);
    /* out: F1..F3, L1..L3, Ld1..Ld3, Ldd1..Ldd3, x, y, xd, yd, detJA. */
    for (i = 0; i < 17; i++) {
        if (!isfinite(out[i])) {
            fprintf(stderr, "the state is out of range (output %d is not finite)\n", i);
            return 1;
        }
    }
    if (out[3] <= 0.0 || out[4] <= 0.0 || out[5] <= 0.0 || fabs(out[16]) < 1e-6) {
        fprintf(stderr, "singular pose (det JA = %g)\n", out[16]);
        return 1;
    }
    printf("F1 = %.9f N\nF2 = %.9f N\nF3 = %.9f N\n", out[0], out[1], out[2]);
    printf("det JA = %.6f m^2\n", out[16]);
    return 0;
}
