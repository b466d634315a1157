/* design.c: the design outputs of librps3 from C (MODEL.md sections 11 and 12): the joint
 * reactions and the hydraulic quantities.
 *
 * Usage: design ROOT SCRATCH
 *   ROOT     the repository root (reads ROOT/params/paper.toml)
 *   SCRATCH  an existing writable directory for the parameter files this test writes
 *
 * It checks the joint reactions against the checkpoints of MODEL.md section 11 (the paper
 * trajectory at t = 0 and pi/2), the frictionless revolute joints (no moment about their axes),
 * the batch against single calls byte for byte, every status with its outputs untouched; and
 * the hydraulic quantities against the formulas of section 12 written out here, the
 * [hydraulics] table from a file and its absence, the validation rules, the batch.
 * Exit status 0 when every check passes; the last line reports the number of checks.
 */
#define _POSIX_C_SOURCE 200809L

#include "rps3.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static unsigned long n_checks, n_failures;

static void check(int ok, const char *what, double a, double b) {
    n_checks++;
    if (!ok) {
        n_failures++;
        fprintf(stderr, "FAIL: %s (%.17g, %.17g)\n", what, a, b);
    }
}

/* The struct layouts the header promises: plain doubles in the documented order. */
typedef char reactions_layout[sizeof(rps3_reactions) == 27 * sizeof(double) ? 1 : -1];
typedef char hydraulic_output_layout[sizeof(rps3_hydraulic_output) == 15 * sizeof(double) ? 1
                                                                                           : -1];
typedef char hydraulics_layout[sizeof(rps3_hydraulics) == 4 * sizeof(double) ? 1 : -1];

static const double PI = 3.14159265358979323846;
static const unsigned char FILL = 0xA5;

/* The paper trajectory of MODEL.md section 8 at time t, as 9 state values. */
static void paper_state(double t, double s[9]) {
    s[0] = 0.516;
    s[1] = 0.03 * sin(t);
    s[2] = 0.03 * cos(t);
    s[3] = 0.0;
    s[4] = 0.03 * cos(t);
    s[5] = -0.03 * sin(t);
    s[6] = 0.0;
    s[7] = -0.03 * sin(t);
    s[8] = -0.03 * cos(t);
}

static int filled(const void *p, size_t n) {
    const unsigned char *b = p;
    size_t i;
    for (i = 0; i < n; i++) {
        if (b[i] != FILL) {
            return 0;
        }
    }
    return 1;
}

static double max_abs3(const double v[3]) {
    double m = 1.0;
    int k;
    for (k = 0; k < 3; k++) {
        if (fabs(v[k]) > m) {
            m = fabs(v[k]);
        }
    }
    return m;
}

/* One row of MODEL.md section 11's table (N and N m). */
typedef struct {
    double t;
    int leg;
    double f_s[3], f_r[3], n_r[3];
} reaction_checkpoint;

static const reaction_checkpoint CHECKPOINTS[] = {
    {0.0, 1, {0, -951.188517, -8526.22526}, {0, 951.319591, 8603.28985}, {0, 0, 0}},
    {0.0,
     2,
     {0.000772797158, 475.75071, -4671.59012},
     {0.000911840089, -475.75071, 4748.34209},
     {233.938966, 0, 0}},
    {1.5707963267948966,
     1,
     {-951.086697, -1520.9566, -8336.74894},
     {951.086697, 1520.95953, 8413.65834},
     {0, 408.432333, -74.1847623}},
    {1.5707963267948966,
     2,
     {221.592659, -8477.54003, -2435.69114},
     {-221.449728, 8477.54003, 2512.58958},
     {-3698.44775, 0, -331.30676}},
    {1.5707963267948966,
     3,
     {661.15518, 9995.1244, -7096.96541},
     {-661.008259, -9995.1244, 7173.89568},
     {4235.79513, 0, 392.485709}},
};

static void compare3(const double got[3], const double want[3], const char *what) {
    double scale = max_abs3(want);
    int k;
    for (k = 0; k < 3; k++) {
        check(fabs(got[k] - want[k]) <= 1e-8 * scale, what, got[k], want[k]);
    }
}

static void check_reactions(const rps3_params *p) {
    size_t c;
    int i, k, status;
    double s[9], bad[9];
    rps3_reactions r, sentinel;
    char msg[256];

    for (c = 0; c < sizeof CHECKPOINTS / sizeof CHECKPOINTS[0]; c++) {
        const reaction_checkpoint *cp = &CHECKPOINTS[c];
        paper_state(cp->t, s);
        status = rps3_joint_reactions(p, s, s + 3, s + 6, &r);
        check(status == RPS3_OK, "reactions at a checkpoint", status, 0);
        compare3(r.f_s[cp->leg - 1], cp->f_s, "f_S checkpoint");
        compare3(r.f_r[cp->leg - 1], cp->f_r, "f_R checkpoint");
        compare3(r.n_r[cp->leg - 1], cp->n_r, "n_R checkpoint");
    }
    /* The revolute joints are frictionless: n_R has no component along X (leg 1) or Y. */
    for (k = 0; k < 40; k++) {
        paper_state(0.1 * k, s);
        status = rps3_joint_reactions(p, s, s + 3, s + 6, &r);
        check(status == RPS3_OK, "reactions on the trajectory", status, 0);
        for (i = 0; i < 3; i++) {
            double along = r.n_r[i][i == 0 ? 0 : 1];
            check(fabs(along) <= 1e-9 * max_abs3(r.n_r[i]), "n_R along the revolute axis", along,
                  0);
        }
    }

    /* Statuses; the output untouched on every error. */
    paper_state(0.0, s);
    memset(&sentinel, FILL, sizeof sentinel);
    r = sentinel;
    status = rps3_joint_reactions(NULL, s, s + 3, s + 6, &r);
    check(status == RPS3_ERR_NULL_POINTER && filled(&r, sizeof r), "NULL p", status, 0);
    status = rps3_joint_reactions(p, s, NULL, s + 6, &r);
    check(status == RPS3_ERR_NULL_POINTER && filled(&r, sizeof r), "NULL qd", status, 0);
    status = rps3_joint_reactions(p, s, s + 3, s + 6, NULL);
    check(status == RPS3_ERR_NULL_POINTER, "NULL out", status, 0);
    memcpy(bad, s, sizeof bad);
    bad[7] = NAN;
    status = rps3_joint_reactions(p, bad, bad + 3, bad + 6, &r);
    check(status == RPS3_ERR_NON_FINITE_INPUT && filled(&r, sizeof r), "NaN betadd", status, 0);
    memcpy(bad, s, sizeof bad);
    bad[0] = 0.2;
    status = rps3_joint_reactions(p, bad, bad + 3, bad + 6, &r);
    check(status == RPS3_ERR_WORKSPACE && filled(&r, sizeof r), "outside the workspace", status,
          0);
    status = rps3_joint_reactions_explain(p, bad, bad + 3, bad + 6, msg, sizeof msg);
    check(status == RPS3_ERR_WORKSPACE && strstr(msg, "limits.leg_length min 0.3 m") != NULL,
          "explained workspace refusal", status, 0);
    if (status != RPS3_ERR_WORKSPACE || strstr(msg, "limits.leg_length") == NULL) {
        fprintf(stderr, "message: %s\n", msg);
    }
    status = rps3_joint_reactions_explain(p, s, s + 3, s + 6, msg, sizeof msg);
    check(status == RPS3_OK && msg[0] == '\0', "explain on success", status, 0);
    {
        rps3_params broken = *p;
        broken.piston.mass = -1.0;
        status = rps3_joint_reactions(&broken, s, s + 3, s + 6, &r);
        check(status == RPS3_ERR_INVALID_PARAMS && filled(&r, sizeof r), "invalid parameters",
              status, 0);
    }

    /* The batch: byte for byte the single calls, stopping at the first failing row. */
    {
        enum { N = 64 };
        static double states[N * 9];
        static rps3_reactions batch[N];
        size_t first_failed = 12345, row;
        for (row = 0; row < N; row++) {
            paper_state(0.1 * (double)row, states + 9 * row);
        }
        memset(batch, FILL, sizeof batch);
        status = rps3_joint_reactions_batch(p, N, states, batch, &first_failed);
        check(status == RPS3_OK && first_failed == N, "batch", status, (double)first_failed);
        for (row = 0; row < N; row++) {
            double *q = states + 9 * row;
            status = rps3_joint_reactions(p, q, q + 3, q + 6, &r);
            check(status == RPS3_OK && memcmp(&r, &batch[row], sizeof r) == 0,
                  "batch row equals the single call", (double)row, 0);
        }
        states[9 * 40] = 0.9; /* row 40 leaves the workspace (legs too long) */
        memset(batch, FILL, sizeof batch);
        status = rps3_joint_reactions_batch(p, N, states, batch, &first_failed);
        check(status == RPS3_ERR_WORKSPACE && first_failed == 40, "batch stops at row 40", status,
              (double)first_failed);
        check(!filled(&batch[39], sizeof batch[39]) && filled(&batch[40], sizeof batch[0] * (N - 40)),
              "rows before the failure written, the others not", 0, 0);
        status = rps3_joint_reactions_batch(p, 0, NULL, NULL, &first_failed);
        check(status == RPS3_OK && first_failed == 0, "empty batch", status, 0);
        status = rps3_joint_reactions_batch(p, 2, states, (rps3_reactions *)(void *)states,
                                            &first_failed);
        check(status == RPS3_ERR_BAD_ARGUMENT && first_failed == 0, "overlapping batch", status, 0);
    }
}

/* Writes ROOT/params/paper.toml followed by `table` to SCRATCH/name; returns 0 on failure. */
static int write_params(const char *root, const char *scratch, const char *name,
                        const char *table, char *path, size_t path_len) {
    char src[8192];
    FILE *in, *out;
    int c;
    snprintf(src, sizeof src, "%s/params/paper.toml", root);
    snprintf(path, path_len, "%s/%s", scratch, name);
    in = fopen(src, "r");
    out = fopen(path, "w");
    if (in == NULL || out == NULL) {
        fprintf(stderr, "cannot copy %s to %s\n", src, path);
        if (in) fclose(in);
        if (out) fclose(out);
        return 0;
    }
    while ((c = fgetc(in)) != EOF) {
        fputc(c, out);
    }
    fprintf(out, "\n%s", table);
    fclose(in);
    return fclose(out) == 0;
}

static int close_rel(double a, double b) {
    return fabs(a - b) <= 1e-12 * (fabs(b) > 1.0 ? fabs(b) : 1.0);
}

static void check_hydraulics(const rps3_params *p, const char *root, const char *scratch) {
    char path[8192], err[1024];
    rps3_hydraulics h, none, broken;
    rps3_hydraulic_output o, sentinel;
    rps3_output full;
    double s[9], a_cap, a_ann;
    int status, i, k;

    paper_state(0.0, s);
    /* From a parameter file: the table, and its absence. */
    if (write_params(root, scratch, "with_hydraulics.toml",
                     "[hydraulics]\nbore_diameter = 0.1\nrod_diameter = 0.056\n"
                     "return_pressure = 3e5\nsupply_pressure = 2.1e7\n",
                     path, sizeof path)) {
        memset(&h, FILL, sizeof h);
        status = rps3_hydraulics_load(path, &h, err, sizeof err);
        check(status == RPS3_OK && err[0] == '\0', "rps3_hydraulics_load", status, 0);
        check(h.bore_diameter == 0.1 && h.rod_diameter == 0.056 && h.return_pressure == 3e5 &&
                  h.supply_pressure == 2.1e7,
              "the table's values", h.bore_diameter, h.supply_pressure);
    } else {
        check(0, "writing the parameter file", 0, 0);
        return;
    }
    snprintf(path, sizeof path, "%s/params/paper.toml", root);
    memset(&none, FILL, sizeof none);
    status = rps3_hydraulics_load(path, &none, err, sizeof err);
    check(status == RPS3_ERR_NO_HYDRAULICS && filled(&none, sizeof none) &&
              strstr(err, "no [hydraulics] table") != NULL,
          "a file without [hydraulics]", status, 0);
    check(strstr(rps3_status_string(RPS3_ERR_NO_HYDRAULICS), "hydraulics") != NULL,
          "status string of RPS3_ERR_NO_HYDRAULICS", 0, 0);
    if (write_params(root, scratch, "minimal.toml",
                     "[hydraulics]\nbore_diameter = 0.08\nrod_diameter = 0.04\n", path,
                     sizeof path)) {
        status = rps3_hydraulics_load(path, &none, err, sizeof err);
        check(status == RPS3_OK && none.return_pressure == 0.0 && isnan(none.supply_pressure),
              "defaults: no return pressure is 0, no supply pressure NaN", status, 0);
    }
    if (write_params(root, scratch, "invalid.toml",
                     "[hydraulics]\nbore_diameter = 0.05\nrod_diameter = 0.05\n", path,
                     sizeof path)) {
        status = rps3_hydraulics_load(path, &none, err, sizeof err);
        check(status == RPS3_ERR_INVALID_PARAMS && strstr(err, "hydraulics.rod_diameter") != NULL,
              "rod = bore in a file", status, 0);
    }

    /* Validation. */
    status = rps3_hydraulics_validate(&h, err, sizeof err);
    check(status == RPS3_OK && err[0] == '\0', "valid sizes", status, 0);
    broken = h;
    broken.rod_diameter = 0.12;
    status = rps3_hydraulics_validate(&broken, err, sizeof err);
    check(status == RPS3_ERR_INVALID_PARAMS && strstr(err, "hydraulics.rod_diameter") != NULL,
          "rod >= bore", status, 0);
    memset(&o, FILL, sizeof o);
    sentinel = o;
    status = rps3_hydraulic_quantities(&broken, s, s, &o);
    check(status == RPS3_ERR_INVALID_PARAMS && filled(&o, sizeof o), "quantities, rod >= bore",
          status, 0);
    broken = h;
    broken.return_pressure = -1.0;
    status = rps3_hydraulics_validate(&broken, err, sizeof err);
    check(status == RPS3_ERR_INVALID_PARAMS && strstr(err, "hydraulics.return_pressure") != NULL,
          "negative return pressure", status, 0);
    broken = h;
    broken.supply_pressure = INFINITY;
    check(rps3_hydraulics_validate(&broken, NULL, 0) == RPS3_ERR_INVALID_PARAMS,
          "infinite supply pressure", 0, 0);

    /* The formulas of section 12, written out here, along the paper trajectory (F from
     * rps3_inverse_dynamics_full, which includes the legs' own inertia and weight). */
    a_cap = PI * 0.1 * 0.1 / 4.0;
    a_ann = PI * (0.1 * 0.1 - 0.056 * 0.056) / 4.0;
    none = h;
    none.supply_pressure = NAN;
    for (k = 0; k < 64; k++) {
        paper_state(0.1 * k, s);
        s[3] = 0.05 * sin(0.37 * k); /* zd: legs extending and retracting */
        status = rps3_inverse_dynamics_full(p, s, s + 3, s + 6, &full);
        check(status == RPS3_OK, "inverse dynamics", status, 0);
        status = rps3_hydraulic_quantities(&h, full.force, full.leg_rate, &o);
        check(status == RPS3_OK, "hydraulic quantities", status, 0);
        for (i = 0; i < 3; i++) {
            double f = full.force[i], ld = full.leg_rate[i];
            double pr = f >= 0 ? (f + 3e5 * a_ann) / a_cap : (-f + 3e5 * a_cap) / a_ann;
            double q = ld >= 0 ? a_cap * ld : a_ann * -ld;
            check(close_rel(o.pressure[i], pr), "load pressure", o.pressure[i], pr);
            check(o.side[i] == (f >= 0 ? 1.0 : -1.0), "side", o.side[i], f);
            check(close_rel(o.flow[i], q), "flow", o.flow[i], q);
            check(o.power[i] == f * ld, "power", o.power[i], f * ld);
            check(close_rel(o.margin[i], 2.1e7 - pr), "margin", o.margin[i], 2.1e7 - pr);
        }
        status = rps3_hydraulic_quantities(&none, full.force, full.leg_rate, &o);
        check(status == RPS3_OK && isnan(o.margin[0]) && isnan(o.margin[1]) && isnan(o.margin[2]),
              "no supply pressure: NaN margins", status, 0);
    }
    {
        double f[3] = {1000.0, NAN, 0.0}, ld[3] = {0.0, 0.0, 0.0};
        o = sentinel;
        status = rps3_hydraulic_quantities(&h, f, ld, &o);
        check(status == RPS3_ERR_NON_FINITE_INPUT && filled(&o, sizeof o), "NaN force", status,
              0);
        status = rps3_hydraulic_quantities(NULL, f, ld, &o);
        check(status == RPS3_ERR_NULL_POINTER && filled(&o, sizeof o), "NULL h", status, 0);
        status = rps3_hydraulic_quantities(&h, f, ld, NULL);
        check(status == RPS3_ERR_NULL_POINTER, "NULL out", status, 0);
    }

    /* The batch: byte for byte the single calls, stopping at the first failing row. */
    {
        enum { N = 32 };
        static double forces[3 * N], rates[3 * N];
        static rps3_hydraulic_output batch[N];
        size_t first_failed = 999, row;
        for (row = 0; row < 3 * N; row++) {
            forces[row] = 9000.0 * sin(0.7 * (double)row);
            rates[row] = 0.02 * cos(1.3 * (double)row);
        }
        memset(batch, FILL, sizeof batch);
        status = rps3_hydraulic_quantities_batch(&h, N, forces, rates, batch, &first_failed);
        check(status == RPS3_OK && first_failed == N, "hydraulics batch", status,
              (double)first_failed);
        for (row = 0; row < N; row++) {
            status = rps3_hydraulic_quantities(&h, forces + 3 * row, rates + 3 * row, &o);
            check(status == RPS3_OK && memcmp(&o, &batch[row], sizeof o) == 0,
                  "hydraulics batch row equals the single call", (double)row, 0);
        }
        rates[3 * 20 + 2] = INFINITY;
        memset(batch, FILL, sizeof batch);
        status = rps3_hydraulic_quantities_batch(&h, N, forces, rates, batch, &first_failed);
        check(status == RPS3_ERR_NON_FINITE_INPUT && first_failed == 20 &&
                  filled(&batch[20], sizeof batch[0] * (N - 20)),
              "hydraulics batch stops at row 20", status, (double)first_failed);
    }
}

int main(int argc, char **argv) {
    rps3_params paper;
    if (argc != 3) {
        fprintf(stderr, "usage: %s ROOT SCRATCH\n", argv[0]);
        return 2;
    }
    if (rps3_params_paper(&paper) != RPS3_OK) {
        fprintf(stderr, "rps3_params_paper failed\n");
        return 1;
    }
    check_reactions(&paper);
    check_hydraulics(&paper, argv[1], argv[2]);
    printf("design: %lu checks, %lu failures\n", n_checks, n_failures);
    return n_failures == 0 ? 0 : 1;
}
