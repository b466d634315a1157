/* Test driver for the committed C kernels: reads one evaluation per line from stdin and
 * prints the outputs with 17 significant digits (exact round trip).
 *   I p[45] s[9]                      -> 17 values of rps3_kernel_inverse
 *   F p[45] q[3] qd[3] force[3]       -> 20 values of rps3_kernel_forward
 *   D p[45] s[9]                      -> 44 values of rps3_kernel_design
 *   W p[45] limits[12] s[9]           -> the verdict of rps3_kernel_workspace on the inverse
 *                                        kernel's outputs, det JA(home) from the same kernel
 *   i, f, d: as I, F, D through the parameter-hoisted kernels (rps3_kernel_<name>_prepare,
 *            then rps3_kernel_<name>_prepared) */
#include <stdio.h>
#include <stdlib.h>
#include "rps3_kernels.h"

static int read_n(double *v, int n) {
    int i;
    for (i = 0; i < n; i++) {
        if (scanf("%lf", &v[i]) != 1) {
            return 0;
        }
    }
    return 1;
}

static void print_n(const double *v, int n) {
    int i;
    for (i = 0; i < n; i++) {
        printf(i ? " %.17g" : "%.17g", v[i]);
    }
    printf("\n");
}

int main(void) {
    char kind[2];
    double p[45], a[9], out[44], limits[12], home[9] = {0}, at_home[17];
    double pre_i[RPS3_KERNEL_INVERSE_PREPARE_PRE_LEN], pre_f[RPS3_KERNEL_FORWARD_PREPARE_PRE_LEN],
        pre_d[RPS3_KERNEL_DESIGN_PREPARE_PRE_LEN];
    while (scanf("%1s", kind) == 1) {
        if (!read_n(p, 45)) {
            return 2;
        }
        if (kind[0] == 'I') {
            if (!read_n(a, 9)) {
                return 2;
            }
            rps3_kernel_inverse(p, a, out);
            print_n(out, 17);
        } else if (kind[0] == 'F') {
            if (!read_n(a, 9)) {
                return 2;
            }
            rps3_kernel_forward(p, a, a + 3, a + 6, out);
            print_n(out, 20);
        } else if (kind[0] == 'D') {
            if (!read_n(a, 9)) {
                return 2;
            }
            rps3_kernel_design(p, a, out);
            print_n(out, 44);
        } else if (kind[0] == 'i' || kind[0] == 'f' || kind[0] == 'd') {
            if (!read_n(a, 9)) {
                return 2;
            }
            if (kind[0] == 'i') {
                rps3_kernel_inverse_prepare(p, pre_i);
                rps3_kernel_inverse_prepared(p, pre_i, a, out);
                print_n(out, 17);
            } else if (kind[0] == 'f') {
                rps3_kernel_forward_prepare(p, pre_f);
                rps3_kernel_forward_prepared(p, pre_f, a, a + 3, a + 6, out);
                print_n(out, 20);
            } else {
                rps3_kernel_design_prepare(p, pre_d);
                rps3_kernel_design_prepared(p, pre_d, a, out);
                print_n(out, 44);
            }
        } else if (kind[0] == 'W') {
            if (!read_n(limits, 12) || !read_n(a, 9)) {
                return 2;
            }
            home[0] = limits[8];
            home[1] = limits[9];
            home[2] = limits[10];
            rps3_kernel_inverse(p, home, at_home);
            rps3_kernel_inverse(p, a, out);
            printf("%d\n", rps3_kernel_workspace(limits, at_home[16], a, out + 3, out[16]));
        } else {
            return 3;
        }
    }
    return 0;
}
