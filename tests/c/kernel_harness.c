/* kernel_harness.c: the standalone generated C kernel (generated/c/rps3_kernels.c, no Rust)
 * against the golden files, from C (tests/c/README.md).
 *
 * Usage: kernel_harness ROOT
 *   ROOT  the repository root (reads the CSV files of ROOT/tests/golden)
 *
 * The kernels are branch-free and check nothing; a caller checks the outputs (finite, leg
 * lengths > 0, |det JA| >= 1e-6), which this harness also exercises at a singular pose.
 */
#include "rps3_kernels.h"
#include "golden.h"
#include "outputs.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GOLDEN_RTOL 1e-10
#define ROUND_TRIP_RTOL 1e-9
#define DET_JA_MIN 1e-6


static char root[4096];

static int load(const char *file, golden_table *t) {
    char path[8192];
    snprintf(path, sizeof path, "%s/tests/golden/%s", root, file);
    return golden_load(path, t);
}

static void check_set(const char *label, const char *file, const double p[45], int paper_time) {
    golden_table t;
    int cols[RPS3_OUT_N], scols[RPS3_STATE_N], c, tcol = -1;
    double scales[RPS3_OUT_N];
    size_t r;
    double max_err = 0.0, max_rt = 0.0, qdd_scale = 0.0;
    if (load(file, &t) != 0) {
        check(0, "%s: cannot read %s", label, file);
        return;
    }
    for (c = 0; c < RPS3_OUT_N; c++) {
        cols[c] = -1;
        if (!rps3_out_golden[c]) {
            continue;
        }
        cols[c] = golden_col(&t, rps3_out_names[c]);
        if (cols[c] < 0) {
            check(0, "%s: no column %s", label, rps3_out_names[c]);
            golden_free(&t);
            return;
        }
        scales[c] = golden_scale(&t, cols[c]);
    }
    for (c = 0; c < 3; c++) {
        if (cols[RPS3_OUT_F1 + c] < 0) {
            check(0, "%s: the forward round trip needs the golden forces", label);
            golden_free(&t);
            return;
        }
    }
    if (paper_time) {
        tcol = golden_col(&t, "t");
    } else {
        for (c = 0; c < RPS3_STATE_N; c++) {
            scols[c] = golden_col(&t, rps3_state_names[c]);
        }
    }
    check(t.n_rows > 0, "%s: rows", label);
    for (r = 0; r < t.n_rows; r++) {
        double s[RPS3_STATE_N];
        if (paper_time) {
            golden_paper_state(golden_at(&t, r, tcol), s);
        } else {
            for (c = 0; c < RPS3_STATE_N; c++) {
                s[c] = golden_at(&t, r, scols[c]);
            }
        }
        for (c = RPS3_STATE_ZDD; c < RPS3_STATE_N; c++) {
            qdd_scale = fabs(s[c]) > qdd_scale ? fabs(s[c]) : qdd_scale;
        }
    }
    for (r = 0; r < t.n_rows; r++) {
        double s[RPS3_STATE_N], out[RPS3_OUT_N], force[3], fwd[RPS3_FWD_N];
        if (paper_time) {
            golden_paper_state(golden_at(&t, r, tcol), s);
        } else {
            for (c = 0; c < RPS3_STATE_N; c++) {
                s[c] = golden_at(&t, r, scols[c]);
            }
        }
        rps3_kernel_inverse(p, s, out);
        for (c = 0; c < RPS3_OUT_N; c++) {
            double want, e;
            if (cols[c] < 0) {
                continue;
            }
            want = golden_at(&t, r, cols[c]);
            e = golden_rel_err(out[c], want, scales[c]);
            max_err = e > max_err ? e : max_err;
            check(golden_close(out[c], want, GOLDEN_RTOL, scales[c]),
                  "%s row %lu: %s = %.17g, golden %.17g", label, (unsigned long)r,
                  rps3_out_names[c], out[c], want);
        }
        for (c = 0; c < 3; c++) {
            force[c] = golden_at(&t, r, cols[RPS3_OUT_F1 + c]);
        }
        rps3_kernel_forward(p, s, s + RPS3_STATE_ZD, force, fwd);
        for (c = 0; c < 3; c++) {
            double got = fwd[RPS3_FWD_ZDD + c];
            double e = golden_rel_err(got, s[RPS3_STATE_ZDD + c], qdd_scale);
            max_rt = e > max_rt ? e : max_rt;
            check(golden_close(got, s[RPS3_STATE_ZDD + c], ROUND_TRIP_RTOL, qdd_scale),
                  "%s row %lu: forward %s = %.17g, state %.17g", label, (unsigned long)r,
                  rps3_fwd_names[RPS3_FWD_ZDD + c], got, s[RPS3_STATE_ZDD + c]);
        }
        /* The forward kernel's leg lengths and det JA are the inverse kernel's. */
        check(golden_close(fwd[RPS3_FWD_L1], out[RPS3_OUT_L1], GOLDEN_RTOL, 1.0) &&
                  golden_close(fwd[RPS3_FWD_L2], out[RPS3_OUT_L2], GOLDEN_RTOL, 1.0) &&
                  golden_close(fwd[RPS3_FWD_L3], out[RPS3_OUT_L3], GOLDEN_RTOL, 1.0) &&
                  golden_close(fwd[RPS3_FWD_DETJA], out[RPS3_OUT_DETJA], GOLDEN_RTOL, 1.0) &&
                  fabs(fwd[RPS3_FWD_DETM]) > 0.0,
              "%s row %lu: forward kernel's L, det JA, det M", label, (unsigned long)r);
    }
    printf("%s: %lu states, max relative error vs golden %.3g (tolerance %g), forward round trip "
           "%.3g (tolerance %g)\n",
           label, (unsigned long)t.n_rows, max_err, GOLDEN_RTOL, max_rt, ROUND_TRIP_RTOL);
    golden_free(&t);
}

int main(int argc, char **argv) {
    golden_table pt;
    double paper[45], h2[45], out[RPS3_OUT_N];
    int c_paper, c_h2;
    size_t i;
    /* The singular pose of the paper robot (derived in harness.c). */
    const double s_sing[RPS3_STATE_N] = {0.086 - 0.416 * 0.101868 / 1.729312, 0, 0, 0, 0, 0, 0, 0, 0};
    if (argc != 2) {
        fprintf(stderr, "usage: %s ROOT\n", argv[0]);
        return 2;
    }
    snprintf(root, sizeof root, "%s", argv[1]);
    if (load("params_flat.csv", &pt) != 0 || pt.n_rows != 45) {
        puts("FAIL: cannot read tests/golden/params_flat.csv (45 rows)");
        return 1;
    }
    c_paper = golden_col(&pt, "paper");
    c_h2 = golden_col(&pt, "h2");
    for (i = 0; i < 45; i++) {
        paper[i] = golden_at(&pt, i, c_paper);
        h2[i] = golden_at(&pt, i, c_h2);
    }
    golden_free(&pt);
    check(paper[3] == 1821.55 && h2[3] == 2100.0, "params_flat.csv: platform masses");

    check_set("kernel, paper trajectory", "paper_trajectory.csv", paper, 1);
    check_set("kernel, random states, paper robot", "random_paper.csv", paper, 0);
    check_set("kernel, random states, h2 robot", "random_h2.csv", h2, 0);

    /* At a singular pose the kernel still returns numbers; det JA tells the caller. */
    rps3_kernel_inverse(paper, s_sing, out);
    check(fabs(out[RPS3_OUT_DETJA]) < DET_JA_MIN, "kernel at the singular pose: det JA = %g",
          out[RPS3_OUT_DETJA]);

    printf("kernel harness: %ld checks, %ld failures\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
