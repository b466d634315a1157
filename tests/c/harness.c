/* harness.c: the C test harness of librps3 (issue 4, tests/c/README.md).
 *
 * Usage: harness ROOT SCRATCH
 *   ROOT     the repository root (reads the CSV files of ROOT/tests/golden and ROOT/params)
 *   SCRATCH  an existing writable directory for the parameter files this test writes
 *
 * It compares librps3 with the reference solver's golden files to 1e-10 relative, checks every
 * status code, scans the workspace limits (MODEL.md section 14) down through the singular pose
 * to z = 0 against a verdict computed here, and calls the library from two threads at once.
 * Exit status 0 when every check passes; the last line reports the number of checks.
 */
#define _POSIX_C_SOURCE 200809L

#include "rps3.h"
#include "golden.h"
#include "outputs.h"

#include <math.h>
#include <pthread.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The golden comparison: 1e-10 relative (see golden_close for the floor near zero). */
#define GOLDEN_RTOL 1e-10
/* forward(q, qd, F_golden) recovers the golden qdd: a round trip through M^-1, whose
 * conditioning (F - h is a small difference of large forces) costs some digits. */
#define ROUND_TRIP_RTOL 1e-9

static char root[4096];
static char scratch[4096];

static void join(char *buf, size_t n, const char *dir, const char *rel) {
    snprintf(buf, n, "%s/%s", dir, rel);
}

/* rps3_output is the inverse kernel's RPS3_OUT_N doubles in its order (outputs.h; the
 * golden comparison would catch a field out of place). */
typedef char rps3_output_layout[sizeof(rps3_output) == RPS3_OUT_N * sizeof(double) ? 1 : -1];

static void out_values(const rps3_output *o, double v[RPS3_OUT_N]) {
    memcpy(v, o, sizeof *o);
}

/* A set of states with the library's answers, for the golden and the threading checks. */
typedef struct case_set {
    const char *label;
    rps3_params params;
    size_t n;
    double *states;      /* n x 9 */
    double *want;        /* n x RPS3_OUT_N, golden outputs (kernel order; 0 where no column) */
    double scale[RPS3_OUT_N]; /* column scales of the golden outputs */
    rps3_output *serial; /* the library's outputs, computed serially */
    double *qdd_serial;  /* n x 3, forward(q, qd, F_golden) */
} case_set;

static int load_cases(case_set *cs, const char *label, const char *file, int paper_time) {
    char path[8192];
    golden_table t;
    size_t r;
    int c, cols[RPS3_OUT_N], state_cols[RPS3_STATE_N], tcol = -1;
    char rel[256];
    snprintf(rel, sizeof rel, "tests/golden/%s", file);
    join(path, sizeof path, root, rel);
    if (golden_load(path, &t) != 0) {
        return -1;
    }
    for (c = 0; c < RPS3_OUT_N; c++) {
        cols[c] = rps3_out_golden[c] ? golden_col(&t, rps3_out_names[c]) : -1;
        if (rps3_out_golden[c] && cols[c] < 0) {
            return -1;
        }
    }
    for (c = 0; c < 3; c++) {
        if (cols[RPS3_OUT_F1 + c] < 0) {
            fprintf(stderr, "%s: the forward round trip needs the golden forces\n", file);
            return -1;
        }
    }
    if (paper_time) {
        tcol = golden_col(&t, "t");
        if (tcol < 0) {
            return -1;
        }
    } else {
        for (c = 0; c < 9; c++) {
            state_cols[c] = golden_col(&t, rps3_state_names[c]);
            if (state_cols[c] < 0) {
                return -1;
            }
        }
    }
    cs->label = label;
    cs->n = t.n_rows;
    cs->states = (double *)malloc(t.n_rows * 9 * sizeof(double));
    cs->want = (double *)malloc(t.n_rows * RPS3_OUT_N * sizeof(double));
    cs->serial = (rps3_output *)malloc(t.n_rows * sizeof(rps3_output));
    cs->qdd_serial = (double *)malloc(t.n_rows * 3 * sizeof(double));
    if (!cs->states || !cs->want || !cs->serial || !cs->qdd_serial) {
        fprintf(stderr, "out of memory\n");
        return -1;
    }
    for (r = 0; r < t.n_rows; r++) {
        if (paper_time) {
            golden_paper_state(golden_at(&t, r, tcol), cs->states + 9 * r);
        } else {
            for (c = 0; c < 9; c++) {
                cs->states[9 * r + (size_t)c] = golden_at(&t, r, state_cols[c]);
            }
        }
        for (c = 0; c < RPS3_OUT_N; c++) {
            cs->want[RPS3_OUT_N * r + (size_t)c] = cols[c] < 0 ? 0.0 : golden_at(&t, r, cols[c]);
        }
    }
    for (c = 0; c < RPS3_OUT_N; c++) {
        cs->scale[c] = cols[c] < 0 ? 0.0 : golden_scale(&t, cols[c]);
    }
    golden_free(&t);
    return 0;
}

static void free_cases(case_set *cs) {
    free(cs->states);
    free(cs->want);
    free(cs->serial);
    free(cs->qdd_serial);
}

/* Every golden row through rps3_inverse_dynamics_full, _dynamics, _batch and forward. */
static void check_golden(case_set *cs) {
    size_t r, first_failed = 12345;
    int c, status;
    double max_err = 0.0, max_rt = 0.0, qdd_scale = 0.0;
    double *batch = (double *)malloc(cs->n * 3 * sizeof(double));
    check(cs->n > 0, "%s: the golden file has rows", cs->label);
    for (r = 0; r < cs->n; r++) {
        for (c = 6; c < 9; c++) {
            double v = fabs(cs->states[9 * r + (size_t)c]);
            qdd_scale = v > qdd_scale ? v : qdd_scale;
        }
    }
    for (r = 0; r < cs->n; r++) {
        const double *s = cs->states + 9 * r;
        const double *want = cs->want + RPS3_OUT_N * r;
        double got[RPS3_OUT_N], force[3], qdd[3];
        rps3_output *o = &cs->serial[r];
        status = rps3_inverse_dynamics_full(&cs->params, s, s + 3, s + 6, o);
        check(status == RPS3_OK, "%s row %lu: full status %d (%s)", cs->label, (unsigned long)r,
              status, rps3_status_string(status));
        out_values(o, got);
        for (c = 0; c < RPS3_OUT_N; c++) {
            double e;
            if (!rps3_out_golden[c]) {
                continue;
            }
            e = golden_rel_err(got[c], want[c], cs->scale[c]);
            max_err = e > max_err ? e : max_err;
            check(golden_close(got[c], want[c], GOLDEN_RTOL, cs->scale[c]),
                  "%s row %lu: %s = %.17g, golden %.17g", cs->label, (unsigned long)r,
                  rps3_out_names[c], got[c], want[c]);
        }
        status = rps3_inverse_dynamics(&cs->params, s, s + 3, s + 6, force);
        check(status == RPS3_OK && memcmp(force, o->force, sizeof force) == 0,
              "%s row %lu: rps3_inverse_dynamics differs from _full", cs->label, (unsigned long)r);
        /* Forward dynamics with the golden forces recovers the state's qdd. */
        status = rps3_forward_dynamics(&cs->params, s, s + 3, want + RPS3_OUT_F1, qdd);
        check(status == RPS3_OK, "%s row %lu: forward status %d", cs->label, (unsigned long)r,
              status);
        for (c = 0; c < 3; c++) {
            double e = golden_rel_err(qdd[c], s[6 + c], qdd_scale);
            max_rt = e > max_rt ? e : max_rt;
            check(golden_close(qdd[c], s[6 + c], ROUND_TRIP_RTOL, qdd_scale),
                  "%s row %lu: forward %s = %.17g, state %.17g", cs->label, (unsigned long)r,
                  rps3_state_names[6 + c], qdd[c], s[6 + c]);
            cs->qdd_serial[3 * r + (size_t)c] = qdd[c];
        }
    }
    if (batch) {
        status = rps3_inverse_dynamics_batch(&cs->params, cs->n, cs->states, batch, &first_failed);
        check(status == RPS3_OK && first_failed == cs->n, "%s: batch status %d, first_failed %lu",
              cs->label, status, (unsigned long)first_failed);
        for (r = 0; r < cs->n; r++) {
            check(memcmp(batch + 3 * r, cs->serial[r].force, 3 * sizeof(double)) == 0,
                  "%s row %lu: batch forces differ from single calls", cs->label,
                  (unsigned long)r);
        }
        free(batch);
    }
    printf("%s: %lu states, max relative error vs golden %.3g (tolerance %g), forward "
           "round trip %.3g (tolerance %g)\n",
           cs->label, (unsigned long)cs->n, max_err, GOLDEN_RTOL, max_rt, ROUND_TRIP_RTOL);
}

/* ---- threads: two threads at once give the serial results bit for bit ---- */

typedef struct thread_job {
    case_set *cs;
    int passes;
    long mismatches;
    long errors;
} thread_job;

static void *thread_main(void *arg) {
    thread_job *job = (thread_job *)arg;
    int pass;
    size_t r;
    for (pass = 0; pass < job->passes; pass++) {
        for (r = 0; r < job->cs->n; r++) {
            const double *s = job->cs->states + 9 * r;
            rps3_output o;
            double qdd[3];
            if (rps3_inverse_dynamics_full(&job->cs->params, s, s + 3, s + 6, &o) != RPS3_OK ||
                rps3_forward_dynamics(&job->cs->params, s, s + 3,
                                      job->cs->want + RPS3_OUT_N * r + RPS3_OUT_F1, qdd) !=
                    RPS3_OK) {
                job->errors++;
                continue;
            }
            if (memcmp(&o, &job->cs->serial[r], sizeof o) != 0 ||
                memcmp(qdd, job->cs->qdd_serial + 3 * r, sizeof qdd) != 0) {
                job->mismatches++;
            }
        }
    }
    return NULL;
}

static void check_threads(case_set *a, case_set *b) {
    pthread_t th[2];
    thread_job jobs[2];
    int i, started[2];
    jobs[0].cs = a;
    jobs[1].cs = b;
    for (i = 0; i < 2; i++) {
        jobs[i].passes = 20;
        jobs[i].mismatches = 0;
        jobs[i].errors = 0;
        started[i] = pthread_create(&th[i], NULL, thread_main, &jobs[i]) == 0;
        check(started[i], "pthread_create %d", i);
    }
    for (i = 0; i < 2; i++) {
        if (started[i]) {
            pthread_join(th[i], NULL);
            check(jobs[i].errors == 0 && jobs[i].mismatches == 0,
                  "thread %d (%s): %ld errors, %ld results differ from the serial ones", i,
                  jobs[i].cs->label, jobs[i].errors, jobs[i].mismatches);
        }
    }
    printf("threads: 2 threads x 20 passes over %lu + %lu states, results identical to serial\n",
           (unsigned long)a->n, (unsigned long)b->n);
}

/* ---- parameters: paper, files, validation messages ---- */

static int write_file(const char *path, const char *text) {
    FILE *f = fopen(path, "wb");
    if (!f) {
        return -1;
    }
    fputs(text, f);
    return fclose(f);
}

static int contains(const char *haystack, const char *needle) {
    return strstr(haystack, needle) != NULL;
}

static void check_params(const rps3_params *paper) {
    rps3_params p, q;
    char err[1024], path[8192];
    int status;

    check(paper->platform.mass == 1821.55 && paper->gravity[2] == -9.81 &&
              paper->leg[1].platform[0] == -0.208 && paper->piston.com_from_tip == 0.141,
          "rps3_params_paper holds the paper's values");
    check(sizeof(rps3_params) == 57 * sizeof(double) && sizeof(rps3_limits) == 12 * sizeof(double),
          "rps3_params is 45 + 12 doubles");
    check(offsetof(rps3_params, limits) == 45 * sizeof(double), "the limits come last");
    check(paper->limits.leg_length[0] == 0.30 && paper->limits.leg_length[1] == 0.60 &&
              paper->limits.z[0] == -INFINITY && paper->limits.z[1] == INFINITY &&
              paper->limits.beta[0] == -INFINITY && paper->limits.gamma[1] == INFINITY &&
              paper->limits.home[0] == 0.516 && paper->limits.home[1] == 0.0 &&
              paper->limits.home[2] == 0.0 && paper->limits.det_ja_ratio == 0.05,
          "rps3_params_paper holds the paper's limits");

    join(path, sizeof path, root, "params/paper.toml");
    status = rps3_params_load(path, &p, err, sizeof err);
    check(status == RPS3_OK && err[0] == '\0', "load params/paper.toml: %d %s", status, err);
    check(memcmp(&p, paper, sizeof p) == 0, "params/paper.toml equals rps3_params_paper");

    /* The same robot as JSON. */
    join(path, sizeof path, scratch, "paper.json");
    check(write_file(path,
                     "{\"gravity\": [0.0, 0.0, -9.81],\n"
                     " \"platform\": {\"mass\": 1821.55, \"inertia\": [[3760.0, 0.0, 0.0], "
                     "[0.0, 840.0, -1070.0], [0.0, -1070.0, 3027.0]],\n"
                     "   \"external_force\": [0, 0, 0], \"external_torque\": [0, 0, 0]},\n"
                     " \"cylinder\": {\"mass\": 5.32, \"com_from_base\": 0.17, "
                     "\"inertia_transverse\": 0.048, \"inertia_axial\": 0.0028},\n"
                     " \"piston\": {\"mass\": 2.52, \"com_from_tip\": 0.141, "
                     "\"inertia_transverse\": 0.02, \"inertia_axial\": 0.0004},\n"
                     " \"leg\": [{\"base\": [0.0, -2.1, 1.336], \"platform\": [0.0, -2.1, 1.25]},\n"
                     "  {\"base\": [-0.208, 2.135, 0.03], \"platform\": [-0.208, 2.057, -0.056]},\n"
                     "  {\"base\": [0.208, 2.135, 0.03], \"platform\": [0.208, 2.057, -0.056]}],\n"
                     " \"limits\": {\"leg_length\": [0.30, 0.60]}}\n") == 0,
          "write %s", path);
    memset(&q, 0, sizeof q);
    status = rps3_params_load(path, &q, err, sizeof err);
    check(status == RPS3_OK && memcmp(&q, paper, sizeof q) == 0, "load paper.json: %d %s", status,
          err);

    /* A missing file: RPS3_ERR_IO, the message names the file; *out untouched. */
    join(path, sizeof path, scratch, "no_such_params.toml");
    memset(&q, 0x5A, sizeof q);
    memcpy(&p, &q, sizeof p);
    status = rps3_params_load(path, &q, err, sizeof err);
    check(status == RPS3_ERR_IO, "missing file: status %d, expected RPS3_ERR_IO", status);
    check(contains(err, "no_such_params.toml") && contains(err, "cannot read"),
          "missing file message names the file: \"%s\"", err);
    check(memcmp(&p, &q, sizeof p) == 0, "a failed load leaves *out untouched");

    /* A wrong extension. */
    join(path, sizeof path, scratch, "params.yaml");
    status = rps3_params_load(path, &q, err, sizeof err);
    check(status == RPS3_ERR_BAD_ARGUMENT && contains(err, ".toml"),
          "wrong extension: status %d \"%s\"", status, err);

    /* Invalid contents: every problem, with key path and value. */
    join(path, sizeof path, scratch, "invalid.toml");
    check(write_file(path, "gravity = [0.0, 0.0, -9.81]\n"
                           "[platform]\nmass = -5.0\n"
                           "inertia = [[3760.0, 0.0, 0.0], [0.0, 840.0, -1070.0], [0.0, -1070.0, 3027.0]]\n"
                           "external_force = [0.0, 0.0, 0.0]\nexternal_torque = [0.0, 0.0, 0.0]\n"
                           "[cylinder]\nmass = 5.32\ncom_from_base = 0.17\n"
                           "inertia_transverse = 0.048\ninertia_axial = 0.0028\n"
                           "[piston]\nmass = 2.52\ncom_from_tip = 0.141\n"
                           "inertia_transverse = 0.02\ninertia_axial = 0.0004\n"
                           "[[leg]]\nbase = [0.0, -2.1, 1.336]\nplatform = [0.0, -2.1, 1.25]\n"
                           "[[leg]]\nbase = [-0.208, 2.135, 0.03]\nplatform = [-0.208, 2.057, -0.056]\n"
                           "[[leg]]\nbase = [0.208, 2.2, 0.03]\nplatform = [0.208, 2.057, -0.056]\n") == 0,
          "write %s", path);
    status = rps3_params_load(path, &q, err, sizeof err);
    check(status == RPS3_ERR_INVALID_PARAMS, "invalid file: status %d", status);
    check(contains(err, "invalid.toml") && contains(err, "platform.mass = -5") &&
              contains(err, "leg[3].base[2] = 2.2") && contains(err, "\n"),
          "invalid file message names the file and both problems: \"%s\"", err);

    /* Malformed TOML: the message has the line. */
    join(path, sizeof path, scratch, "malformed.toml");
    check(write_file(path, "gravity = [0.0, 0.0, -9.81]\n[platform\nmass = 1.0\n") == 0, "write %s",
          path);
    status = rps3_params_load(path, &q, err, sizeof err);
    check(status == RPS3_ERR_INVALID_PARAMS && contains(err, "malformed.toml:2:"),
          "malformed file: status %d \"%s\"", status, err);

    /* Message buffers: always NUL-terminated, cut to err_len - 1 bytes; NULL allowed. */
    join(path, sizeof path, scratch, "no_such_params.toml");
    memset(err, 'x', sizeof err);
    status = rps3_params_load(path, &q, err, 8);
    check(status == RPS3_ERR_IO && strlen(err) == 7 && err[8] == 'x',
          "err_len 8: message cut to 7 bytes and terminated, nothing written past it");
    memset(err, 'x', sizeof err);
    status = rps3_params_load(path, &q, err, 1);
    check(status == RPS3_ERR_IO && err[0] == '\0' && err[1] == 'x', "err_len 1: empty message");
    memset(err, 'x', sizeof err);
    status = rps3_params_load(path, &q, err, 0);
    check(status == RPS3_ERR_IO && err[0] == 'x', "err_len 0: nothing written");
    check(rps3_params_load(path, &q, NULL, 0) == RPS3_ERR_IO, "err NULL: status still returned");

    /* NULL pointers. */
    check(rps3_params_paper(NULL) == RPS3_ERR_NULL_POINTER, "rps3_params_paper(NULL)");
    status = rps3_params_load(NULL, &q, err, sizeof err);
    check(status == RPS3_ERR_NULL_POINTER && contains(err, "path"), "load(NULL path): %d \"%s\"",
          status, err);
    join(path, sizeof path, root, "params/paper.toml");
    status = rps3_params_load(path, NULL, err, sizeof err);
    check(status == RPS3_ERR_NULL_POINTER && contains(err, "out"), "load(NULL out): %d \"%s\"",
          status, err);
    status = rps3_params_validate(NULL, err, sizeof err);
    check(status == RPS3_ERR_NULL_POINTER, "validate(NULL): %d", status);

    /* Validation of hand-edited structs: each rule names its key. */
    status = rps3_params_validate(paper, err, sizeof err);
    check(status == RPS3_OK && err[0] == '\0', "validate(paper): %d \"%s\"", status, err);
    q = *paper;
    q.platform.mass = -1.0;
    status = rps3_params_validate(&q, err, sizeof err);
    check(status == RPS3_ERR_INVALID_PARAMS && contains(err, "platform.mass = -1") &&
              contains(err, "mass > 0"),
          "validate(mass -1): %d \"%s\"", status, err);
    q = *paper;
    q.platform.inertia[0][1] = 5.0;
    status = rps3_params_validate(&q, err, sizeof err);
    check(status == RPS3_ERR_INVALID_PARAMS && contains(err, "platform.inertia[1,2]"),
          "validate(asymmetric inertia): %d \"%s\"", status, err);
    q = *paper;
    q.leg[2].platform[2] = -0.05;
    status = rps3_params_validate(&q, err, sizeof err);
    check(status == RPS3_ERR_INVALID_PARAMS && contains(err, "leg[3].platform[3]"),
          "validate(leg geometry): %d \"%s\"", status, err);
    q = *paper;
    q.gravity[0] = NAN;
    q.cylinder.inertia_axial = 1.0;
    status = rps3_params_validate(&q, err, sizeof err);
    check(status == RPS3_ERR_INVALID_PARAMS && contains(err, "gravity[1]") &&
              contains(err, "cylinder.inertia_axial") && contains(err, "\n"),
          "validate(two problems): %d \"%s\"", status, err);
}

/* ---- evaluation errors ---- */

#define SENTINEL 123456.789

static int untouched(const double *v, size_t n) {
    size_t i;
    for (i = 0; i < n; i++) {
        if (v[i] != SENTINEL) {
            return 0;
        }
    }
    return 1;
}

static void fill(double *v, size_t n) {
    size_t i;
    for (i = 0; i < n; i++) {
        v[i] = SENTINEL;
    }
}

static void check_eval_errors(const rps3_params *paper) {
    static const double q[3] = {0.516, 0.01, 0.03}, qd[3] = {0.01, 0.02, -0.03},
                        qdd[3] = {0.1, -0.2, 0.3};
    double f[3], out_qdd[3], s[9], states[27], forces[9];
    rps3_output o;
    rps3_params bad, legs, loose;
    size_t first_failed, i;
    int status, k;
    char msg[256];
    const double nonfinite[3] = {NAN, INFINITY, -INFINITY};
    /* A singular pose of the paper robot: at beta = gamma = 0, qd = 0, the rows of JA are
     * (h, 0, -0.078 * 1.306 - 2.1 h) / l1, (1, 0.208, 2.057), (1, -0.208, 2.057) with
     * h = z - 0.086, so det JA = (1.729312 h + 0.416 * 0.101868) / l1 vanishes at
     * h = -0.416 * 0.101868 / 1.729312. */
    const double z_singular = 0.086 - 0.416 * 0.101868 / 1.729312;
    const double q_sing[3] = {z_singular, 0.0, 0.0}, zero[3] = {0.0, 0.0, 0.0};
    const double q_near[3] = {z_singular + 1e-3, 0.0, 0.0};
    /* 2e-8 m above it (on the home side), |det JA| is about 4e-7 m^2. */
    const double q_almost[3] = {z_singular + 2e-8, 0.0, 0.0};
    const double huge_qd[3] = {0.0, 1e160, 0.0};

    /* NULL pointers, one argument at a time; outputs untouched. */
    fill(f, 3);
    check(rps3_inverse_dynamics(NULL, q, qd, qdd, f) == RPS3_ERR_NULL_POINTER && untouched(f, 3),
          "inverse: NULL p");
    check(rps3_inverse_dynamics(paper, NULL, qd, qdd, f) == RPS3_ERR_NULL_POINTER &&
              untouched(f, 3),
          "inverse: NULL q");
    check(rps3_inverse_dynamics(paper, q, NULL, qdd, f) == RPS3_ERR_NULL_POINTER &&
              untouched(f, 3),
          "inverse: NULL qd");
    check(rps3_inverse_dynamics(paper, q, qd, NULL, f) == RPS3_ERR_NULL_POINTER && untouched(f, 3),
          "inverse: NULL qdd");
    check(rps3_inverse_dynamics(paper, q, qd, qdd, NULL) == RPS3_ERR_NULL_POINTER,
          "inverse: NULL force");
    check(rps3_inverse_dynamics_full(NULL, q, qd, qdd, &o) == RPS3_ERR_NULL_POINTER,
          "full: NULL p");
    check(rps3_inverse_dynamics_full(paper, NULL, qd, qdd, &o) == RPS3_ERR_NULL_POINTER,
          "full: NULL q");
    check(rps3_inverse_dynamics_full(paper, q, NULL, qdd, &o) == RPS3_ERR_NULL_POINTER,
          "full: NULL qd");
    check(rps3_inverse_dynamics_full(paper, q, qd, NULL, &o) == RPS3_ERR_NULL_POINTER,
          "full: NULL qdd");
    check(rps3_inverse_dynamics_full(paper, q, qd, qdd, NULL) == RPS3_ERR_NULL_POINTER,
          "full: NULL out");
    fill(out_qdd, 3);
    check(rps3_forward_dynamics(NULL, q, qd, f, out_qdd) == RPS3_ERR_NULL_POINTER &&
              untouched(out_qdd, 3),
          "forward: NULL p");
    check(rps3_forward_dynamics(paper, NULL, qd, f, out_qdd) == RPS3_ERR_NULL_POINTER,
          "forward: NULL q");
    check(rps3_forward_dynamics(paper, q, NULL, f, out_qdd) == RPS3_ERR_NULL_POINTER,
          "forward: NULL qd");
    check(rps3_forward_dynamics(paper, q, qd, NULL, out_qdd) == RPS3_ERR_NULL_POINTER,
          "forward: NULL force");
    check(rps3_forward_dynamics(paper, q, qd, f, NULL) == RPS3_ERR_NULL_POINTER,
          "forward: NULL qdd");
    for (i = 0; i < 3; i++) {
        memcpy(states + 9 * i, q, sizeof q);
        memcpy(states + 9 * i + 3, qd, sizeof qd);
        memcpy(states + 9 * i + 6, qdd, sizeof qdd);
    }
    first_failed = 99;
    check(rps3_inverse_dynamics_batch(NULL, 3, states, forces, &first_failed) ==
                  RPS3_ERR_NULL_POINTER &&
              first_failed == 0,
          "batch: NULL p");
    check(rps3_inverse_dynamics_batch(paper, 3, NULL, forces, &first_failed) ==
              RPS3_ERR_NULL_POINTER,
          "batch: NULL states");
    check(rps3_inverse_dynamics_batch(paper, 3, states, NULL, &first_failed) ==
              RPS3_ERR_NULL_POINTER,
          "batch: NULL forces");
    first_failed = 99;
    check(rps3_inverse_dynamics_batch(paper, 0, NULL, NULL, &first_failed) == RPS3_OK &&
              first_failed == 0,
          "batch: n = 0 with NULL arrays is fine");
    check(rps3_inverse_dynamics_batch(paper, 3, states, forces, NULL) == RPS3_OK,
          "batch: first_failed may be NULL");
    check(rps3_inverse_dynamics_batch(paper, SIZE_MAX, states, forces, &first_failed) ==
              RPS3_ERR_BAD_ARGUMENT,
          "batch: n = SIZE_MAX is refused before any access");

    /* Aliasing: output over an input. */
    memcpy(s, q, sizeof q);
    memcpy(s + 3, qd, sizeof qd);
    memcpy(s + 6, qdd, sizeof qdd);
    check(rps3_inverse_dynamics(paper, q, qd, qdd, f) == RPS3_OK, "inverse at a regular pose");
    status = rps3_inverse_dynamics(paper, s, s + 3, s + 6, s + 6);
    check(status == RPS3_OK && memcmp(s + 6, f, sizeof f) == 0, "force may alias qdd");

    /* NaN and infinities in each of the nine state values, and in the forces. */
    for (k = 0; k < 9; k++) {
        int j;
        for (j = 0; j < 3; j++) {
            double st[9];
            memcpy(st, q, sizeof q);
            memcpy(st + 3, qd, sizeof qd);
            memcpy(st + 6, qdd, sizeof qdd);
            st[k] = nonfinite[j];
            fill(f, 3);
            status = rps3_inverse_dynamics(paper, st, st + 3, st + 6, f);
            check(status == RPS3_ERR_NON_FINITE_INPUT && untouched(f, 3),
                  "inverse: %s = %g gives %d", rps3_state_names[k], st[k], status);
            status = rps3_inverse_dynamics_full(paper, st, st + 3, st + 6, &o);
            check(status == RPS3_ERR_NON_FINITE_INPUT, "full: %s = %g gives %d", rps3_state_names[k],
                  st[k], status);
            if (k < 6) {
                double force[3] = {8000.0, 4000.0, 4000.0};
                status = rps3_forward_dynamics(paper, st, st + 3, force, out_qdd);
                check(status == RPS3_ERR_NON_FINITE_INPUT, "forward: %s = %g gives %d",
                      rps3_state_names[k], st[k], status);
            } else {
                double force[3] = {8000.0, 4000.0, 4000.0};
                force[k - 6] = nonfinite[j];
                status = rps3_forward_dynamics(paper, q, qd, force, out_qdd);
                check(status == RPS3_ERR_NON_FINITE_INPUT, "forward: F%d = %g gives %d", k - 5,
                      force[k - 6], status);
            }
        }
    }

    /* The singular pose of the paper robot is far outside its workspace: its legs 2 and 3 are
     * 0.025 m long, below limits.leg_length = [0.30, 0.60]. */
    fill(f, 3);
    status = rps3_inverse_dynamics(paper, q_sing, zero, zero, f);
    check(status == RPS3_ERR_WORKSPACE && untouched(f, 3),
          "inverse at the singular pose z = %.17g: %d (%s)", z_singular, status,
          rps3_status_string(status));
    status = rps3_inverse_dynamics_full(paper, q_sing, zero, zero, &o);
    check(status == RPS3_ERR_WORKSPACE, "full at the singular pose: %d", status);
    fill(out_qdd, 3);
    status = rps3_forward_dynamics(paper, q_sing, zero, f, out_qdd);
    check(status == RPS3_ERR_WORKSPACE && untouched(out_qdd, 3),
          "forward at the singular pose: %d", status);
    status = rps3_inverse_dynamics_explain(paper, q_sing, zero, zero, msg, sizeof msg);
    check(status == RPS3_ERR_WORKSPACE && contains(msg, "limits.leg_length min 0.3 m") &&
              contains(msg, "leg 1 length 0.08") && contains(msg, "is below"),
          "explain at the singular pose: %d \"%s\"", status, msg);

    /* With limits that admit it (legs of 0.01 to 3 m, det_ja_ratio 1e-300), the absolute
     * singularity check is what refuses the pose; 1 mm away it is fine. */
    loose = *paper;
    loose.limits.leg_length[0] = 0.01;
    loose.limits.leg_length[1] = 3.0;
    loose.limits.det_ja_ratio = 1e-300;
    check(rps3_params_validate(&loose, msg, sizeof msg) == RPS3_OK, "loose limits are valid: %s",
          msg);
    fill(f, 3);
    status = rps3_inverse_dynamics(&loose, q_almost, zero, zero, f);
    check(status == RPS3_ERR_SINGULAR_POSE && untouched(f, 3),
          "inverse 2e-8 m from the singular pose: %d (%s)", status, rps3_status_string(status));
    status = rps3_inverse_dynamics_full(&loose, q_almost, zero, zero, &o);
    check(status == RPS3_ERR_SINGULAR_POSE, "full near the singular pose: %d", status);
    status = rps3_forward_dynamics(&loose, q_almost, zero, f, out_qdd);
    check(status == RPS3_ERR_SINGULAR_POSE, "forward near the singular pose: %d", status);
    status = rps3_inverse_dynamics_explain(&loose, q_almost, zero, zero, msg, sizeof msg);
    check(status == RPS3_ERR_SINGULAR_POSE && contains(msg, "singular pose: |det JA| = "),
          "explain near the singular pose: %d \"%s\"", status, msg);
    status = rps3_inverse_dynamics_full(&loose, q_near, zero, zero, &o);
    check(status == RPS3_OK && fabs(o.det_ja) > 1e-3 && fabs(o.det_ja) < 0.5,
          "1 mm from the singular pose: %d, det JA = %g", status, o.det_ja);
    /* The default det_ja_ratio 0.05 refuses that pose: det JA there is about 1 %% of home's. */
    loose.limits.det_ja_ratio = 0.05;
    status = rps3_inverse_dynamics_explain(&loose, q_near, zero, zero, msg, sizeof msg);
    check(status == RPS3_ERR_WORKSPACE && contains(msg, "is below limits.det_ja_ratio 0.05") &&
              contains(msg, "det JA / det JA(home) = 0.01"),
          "1 mm from the singular pose, ratio 0.05: %d \"%s\"", status, msg);

    /* Batch: row 1 outside the workspace. Row 0 is written, rows 1 and 2 are not. */
    memcpy(states + 9, q_sing, sizeof q_sing);
    memset(states + 12, 0, 6 * sizeof(double));
    fill(forces, 9);
    first_failed = 99;
    status = rps3_inverse_dynamics_batch(paper, 3, states, forces, &first_failed);
    check(status == RPS3_ERR_WORKSPACE && first_failed == 1, "batch: %d, first_failed %lu",
          status, (unsigned long)first_failed);
    check(!untouched(forces, 3) && untouched(forces + 3, 6),
          "batch: rows before the failure written, the rest untouched");
    /* Row 1 near the singular pose under the admitting limits: RPS3_ERR_SINGULAR_POSE. */
    loose.limits.det_ja_ratio = 1e-300;
    memcpy(states + 9, q_almost, sizeof q_almost);
    fill(forces, 9);
    first_failed = 99;
    status = rps3_inverse_dynamics_batch(&loose, 3, states, forces, &first_failed);
    check(status == RPS3_ERR_SINGULAR_POSE && first_failed == 1,
          "batch near the singular pose: %d, first_failed %lu", status,
          (unsigned long)first_failed);
    check(!untouched(forces, 3) && untouched(forces + 3, 6),
          "batch: rows before the failure written, the rest untouched");

    /* Leg length zero: a robot whose joints coincide at q = 0 (valid parameters; the home
     * pose's legs are 0.516 m). Limits with leg_length min > 0, which every evaluation
     * requires, refuse such a pose first: RPS3_ERR_LEG_LENGTH cannot be returned. */
    legs = *paper;
    for (k = 0; k < 3; k++) {
        static const double pts[3][3] = {{0.0, -2.0, 1.0}, {-0.25, 2.0, 0.0}, {0.25, 2.0, 0.0}};
        memcpy(legs.leg[k].base, pts[k], sizeof pts[k]);
        memcpy(legs.leg[k].platform, pts[k], sizeof pts[k]);
    }
    check(rps3_params_validate(&legs, NULL, 0) == RPS3_OK, "coincident-joint robot is valid");
    status = rps3_inverse_dynamics(&legs, zero, zero, zero, f);
    check(status == RPS3_ERR_WORKSPACE, "zero leg length: %d (%s)", status,
          rps3_status_string(status));
    status = rps3_inverse_dynamics_explain(&legs, zero, zero, zero, msg, sizeof msg);
    check(status == RPS3_ERR_WORKSPACE &&
              contains(msg, "leg 1 length 0 m is below limits.leg_length min 0.3 m"),
          "zero leg length explained: %d \"%s\"", status, msg);

    /* A finite state so fast that the forces overflow. */
    status = rps3_inverse_dynamics(paper, q, huge_qd, zero, f);
    check(status == RPS3_ERR_NON_FINITE_OUTPUT, "overflowing forces: %d (%s)", status,
          rps3_status_string(status));

    /* Invalid parameters reach no kernel. */
    bad = *paper;
    bad.platform.mass = -1.0;
    check(rps3_inverse_dynamics(&bad, q, qd, qdd, f) == RPS3_ERR_INVALID_PARAMS,
          "inverse with invalid params");
    check(rps3_inverse_dynamics_full(&bad, q, qd, qdd, &o) == RPS3_ERR_INVALID_PARAMS,
          "full with invalid params");
    check(rps3_forward_dynamics(&bad, q, qd, f, out_qdd) == RPS3_ERR_INVALID_PARAMS,
          "forward with invalid params");
    check(rps3_inverse_dynamics_batch(&bad, 3, states, forces, &first_failed) ==
                  RPS3_ERR_INVALID_PARAMS &&
              first_failed == 0,
          "batch with invalid params");
    bad = *paper;
    bad.leg[0].base[2] = NAN;
    check(rps3_inverse_dynamics(&bad, q, qd, qdd, f) == RPS3_ERR_INVALID_PARAMS,
          "inverse with a NaN parameter");
    /* The cheap check of every evaluation (see the top of rps3.h), rule by rule. */
    bad = *paper;
    bad.platform.inertia[2][1] = -1000.0;
    check(rps3_inverse_dynamics(&bad, q, qd, qdd, f) == RPS3_ERR_INVALID_PARAMS,
          "inverse with an asymmetric platform inertia");
    bad = *paper;
    bad.leg[2].base[1] = 2.2;
    check(rps3_inverse_dynamics(&bad, q, qd, qdd, f) == RPS3_ERR_INVALID_PARAMS,
          "inverse with legs 2 and 3 not mirror images");
    bad = *paper;
    bad.piston.inertia_axial = 1.0;
    check(rps3_forward_dynamics(&bad, q, qd, f, out_qdd) == RPS3_ERR_INVALID_PARAMS,
          "forward with axial inertia > 2 x transverse");
    bad = *paper;
    bad.cylinder.com_from_base = -0.1;
    check(rps3_inverse_dynamics_full(&bad, q, qd, qdd, &o) == RPS3_ERR_INVALID_PARAMS,
          "full with a negative centre-of-mass offset");
}

/* ---- workspace limits (MODEL.md section 14) ---- */

static double dot3(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Leg lengths and det JA at q = (z, beta, gamma), computed here from MODEL.md section 2
 * without the library: P = (x, y, z) from the constraints of legs 1 and 2, tips P + R b_i,
 * l_i = |P + R b_i - a_i|, and JA = dl/dq by differentiating the tips directly (row i:
 * s_i . d(P + R b_i)/dq_k, with dR/dbeta and dR/dgamma written out), not through the
 * J1A J2A chain of section 3 that the library and the reference use. */
static void pose_kinematics(const rps3_params *p, const double q[3], double len[3],
                            double *det_ja) {
    const double cb = cos(q[1]), sb = sin(q[1]), cg = cos(q[2]), sg = sin(q[2]);
    const double r[3][3] = {{cb, sb * sg, sb * cg}, {0.0, cg, -sg}, {-sb, cb * sg, cb * cg}};
    const double dr[3][3][3] = {
        {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}},
        {{-sb, cb * sg, cb * cg}, {0.0, 0.0, 0.0}, {-cb, -sb * sg, -sb * cg}},
        {{0.0, sb * cg, -sb * sg}, {0.0, -sg, -cg}, {0.0, cb * cg, -cb * sg}}};
    const double *b1 = p->leg[0].platform, *b2 = p->leg[1].platform;
    double pos[3], dpos[3][3], ja[3][3];
    int i, k, c;
    pos[0] = p->leg[0].base[0] - dot3(r[0], b1);
    pos[1] = p->leg[1].base[1] - dot3(r[1], b2);
    pos[2] = q[0];
    for (k = 0; k < 3; k++) {
        dpos[k][0] = -dot3(dr[k][0], b1);
        dpos[k][1] = -dot3(dr[k][1], b2);
        dpos[k][2] = k == 0 ? 1.0 : 0.0;
    }
    for (i = 0; i < 3; i++) {
        const double *a = p->leg[i].base, *b = p->leg[i].platform;
        double l[3], s[3];
        for (c = 0; c < 3; c++) {
            l[c] = pos[c] + dot3(r[c], b) - a[c];
        }
        len[i] = sqrt(dot3(l, l));
        for (c = 0; c < 3; c++) {
            s[c] = l[c] / len[i];
        }
        for (k = 0; k < 3; k++) {
            double tip[3];
            for (c = 0; c < 3; c++) {
                tip[c] = dpos[k][c] + dot3(dr[k][c], b);
            }
            ja[i][k] = dot3(s, tip);
        }
    }
    *det_ja = ja[0][0] * (ja[1][1] * ja[2][2] - ja[1][2] * ja[2][1]) -
              ja[0][1] * (ja[1][0] * ja[2][2] - ja[1][2] * ja[2][0]) +
              ja[0][2] * (ja[1][0] * ja[2][1] - ja[1][1] * ja[2][0]);
}

/* The verdict of MODEL.md section 14 on a pose, in the documented order (z, beta, gamma,
 * each leg's length, det JA / det JA(home)). */
typedef struct verdict {
    int inside;
    const char *key; /* "limits.z", ..., for a pose outside */
    int leg;         /* 1..3 for limits.leg_length */
    int below;       /* 1: below the min, 0: above the max */
    int near_bound;  /* some compared value is within 1e-9 (relative) of its bound */
} verdict;

static int close_to_bound(double v, double bound) {
    return isfinite(bound) && fabs(v - bound) <= 1e-9 * (fabs(bound) > 1e-3 ? fabs(bound) : 1e-3);
}

static verdict workspace_verdict(const rps3_params *p, const double q[3], const double len[3],
                                 double det_ja, double det_home) {
    static const char *const coord_keys[3] = {"limits.z", "limits.beta", "limits.gamma"};
    const double *ranges[3];
    verdict v;
    double ratio = det_ja / det_home;
    int k;
    ranges[0] = p->limits.z;
    ranges[1] = p->limits.beta;
    ranges[2] = p->limits.gamma;
    v.inside = 0;
    v.key = NULL;
    v.leg = 0;
    v.below = 0;
    v.near_bound = close_to_bound(ratio, p->limits.det_ja_ratio);
    for (k = 0; k < 3; k++) {
        v.near_bound |= close_to_bound(q[k], ranges[k][0]) || close_to_bound(q[k], ranges[k][1]) ||
                        close_to_bound(len[k], p->limits.leg_length[0]) ||
                        close_to_bound(len[k], p->limits.leg_length[1]);
    }
    for (k = 0; k < 3; k++) {
        if (q[k] < ranges[k][0] || q[k] > ranges[k][1]) {
            v.key = coord_keys[k];
            v.below = q[k] < ranges[k][0];
            return v;
        }
    }
    for (k = 0; k < 3; k++) {
        if (len[k] < p->limits.leg_length[0] || len[k] > p->limits.leg_length[1]) {
            v.key = "limits.leg_length";
            v.leg = k + 1;
            v.below = len[k] < p->limits.leg_length[0];
            return v;
        }
    }
    if (!(ratio >= p->limits.det_ja_ratio)) {
        v.key = "limits.det_ja_ratio";
        v.below = 1;
        return v;
    }
    v.inside = 1;
    return v;
}

/* Counts of one scan. */
typedef struct scan_stats {
    long states, accepted, refused, near_bound, by_key[5];
    double max_len_err, max_det_err;
} scan_stats;

static const char *const SCAN_KEYS[5] = {"limits.leg_length", "limits.det_ja_ratio", "limits.z",
                                         "limits.beta", "limits.gamma"};

/* One state through every evaluation function and both explain functions, against the
 * verdict computed here. `force` receives the inverse forces (SENTINEL when refused). */
static void scan_state(const rps3_params *p, double det_home, const double s[9],
                       scan_stats *st, double force[3], const char *label) {
    static const double f_fwd[3] = {8600.0, 4700.0, 4700.0};
    double len[3], det_ja, qdd[3];
    char msg[256], fmsg[256], want[64];
    rps3_output o;
    verdict v;
    int inv, full, fwd, inv_x, fwd_x, k;
    pose_kinematics(p, s, len, &det_ja);
    v = workspace_verdict(p, s, len, det_ja, det_home);
    fill(force, 3);
    fill(qdd, 3);
    inv = rps3_inverse_dynamics(p, s, s + 3, s + 6, force);
    full = rps3_inverse_dynamics_full(p, s, s + 3, s + 6, &o);
    fwd = rps3_forward_dynamics(p, s, s + 3, f_fwd, qdd);
    memset(msg, 'x', sizeof msg);
    memset(fmsg, 'x', sizeof fmsg);
    inv_x = rps3_inverse_dynamics_explain(p, s, s + 3, s + 6, msg, sizeof msg);
    fwd_x = rps3_forward_dynamics_explain(p, s, s + 3, f_fwd, fmsg, sizeof fmsg);
    st->states++;
    check(inv == full && inv == inv_x && fwd == fwd_x,
          "%s z = %.17g: statuses inverse %d, full %d, explain %d, forward %d, explain %d",
          label, s[0], inv, full, inv_x, fwd, fwd_x);
    if (v.near_bound) {
        /* Within 1e-9 of a bound the two computations may round to different sides. */
        st->near_bound++;
        return;
    }
    if (v.inside) {
        st->accepted++;
        check(inv == RPS3_OK && fwd == RPS3_OK && msg[0] == '\0' && fmsg[0] == '\0',
              "%s z = %.17g beta %g gamma %g: inside the workspace, but inverse %d forward %d "
              "(\"%s\")",
              label, s[0], s[1], s[2], inv, fwd, msg);
        if (full == RPS3_OK) {
            for (k = 0; k < 3; k++) {
                double e = fabs(o.leg_len[k] - len[k]) / len[k];
                st->max_len_err = e > st->max_len_err ? e : st->max_len_err;
                check(e <= 1e-12, "%s z = %.17g: leg %d length %.17g, here %.17g", label, s[0],
                      k + 1, o.leg_len[k], len[k]);
            }
            {
                double e = fabs(o.det_ja - det_ja) / fabs(det_home);
                st->max_det_err = e > st->max_det_err ? e : st->max_det_err;
                check(e <= 1e-12, "%s z = %.17g: det JA %.17g, here %.17g", label, s[0],
                      o.det_ja, det_ja);
            }
            check(memcmp(force, o.force, sizeof o.force) == 0 && isfinite(force[0]) &&
                      isfinite(force[1]) && isfinite(force[2]) && isfinite(qdd[0]),
                  "%s z = %.17g: finite results, inverse = full", label, s[0]);
        }
        return;
    }
    st->refused++;
    for (k = 0; k < 5; k++) {
        if (strcmp(v.key, SCAN_KEYS[k]) == 0) {
            st->by_key[k]++;
        }
    }
    if (v.leg > 0) {
        snprintf(want, sizeof want, "leg %d length ", v.leg);
    } else {
        snprintf(want, sizeof want, "%s = ", v.key[7] == 'd' ? "det JA / det JA(home)" : v.key + 7);
    }
    check(inv == RPS3_ERR_WORKSPACE && fwd == RPS3_ERR_WORKSPACE && untouched(force, 3) &&
              untouched(qdd, 3),
          "%s z = %.17g beta %g gamma %g: outside (%s), but inverse %d forward %d", label, s[0],
          s[1], s[2], v.key, inv, fwd);
    /* (the forward kernel computes the same lengths by other operations: its message may
     * differ in the last digits of the value) */
    check(contains(msg, v.key) && contains(msg, want) &&
              contains(msg, v.below ? " is below " : " is above ") && contains(fmsg, v.key) &&
              contains(fmsg, want),
          "%s z = %.17g: expected \"%s...%s\" (%s), inverse explains \"%s\", forward \"%s\"",
          label, s[0], want, v.key, v.below ? "below" : "above", msg, fmsg);
}

/* A scan in z at fixed (beta, gamma): from 0.6 m down to 0 in steps of 1e-3 m, then +-3 mm
 * around the singular pose in steps of 1e-5 m; and the same states as one batch, which must
 * stop at the first state outside with RPS3_ERR_WORKSPACE. */
static void scan_workspace(const rps3_params *p, const char *label, double beta, double gamma,
                           scan_stats *st) {
    const double z_singular = 0.086 - 0.416 * 0.101868 / 1.729312;
    enum { COARSE = 601, FINE = 601, N = COARSE + FINE };
    double *states = (double *)malloc(N * 9 * sizeof(double));
    double *single = (double *)malloc(N * 3 * sizeof(double));
    double *batch = (double *)malloc(N * 3 * sizeof(double));
    double home_len[3], det_home;
    size_t i, first_failed = 12345, first_out = N;
    int status, first_out_near = 0;
    char err[512];
    if (!states || !single || !batch) {
        check(0, "out of memory");
        free(states);
        free(single);
        free(batch);
        return;
    }
    check(rps3_params_validate(p, err, sizeof err) == RPS3_OK, "%s: valid parameters: %s", label,
          err);
    pose_kinematics(p, p->limits.home, home_len, &det_home);
    for (i = 0; i < N; i++) {
        double *s = states + 9 * i;
        s[0] = i < COARSE ? 0.6 - 1e-3 * (double)i
                          : z_singular + 3e-3 - 1e-5 * (double)(i - COARSE);
        s[1] = beta;
        s[2] = gamma;
        s[3] = 0.01;
        s[4] = 0.02;
        s[5] = -0.01;
        s[6] = 0.1;
        s[7] = -0.05;
        s[8] = 0.02;
    }
    for (i = 0; i < N; i++) {
        long refused_before = st->refused, near_before = st->near_bound;
        scan_state(p, det_home, states + 9 * i, st, single + 3 * i, label);
        if (first_out == N && (st->refused > refused_before || st->near_bound > near_before)) {
            first_out = i;
            first_out_near = st->near_bound > near_before;
        }
    }
    /* The batch: the rows before the first state outside are the single calls' results. */
    fill(batch, 3 * N);
    status = rps3_inverse_dynamics_batch(p, N, states, batch, &first_failed);
    if (first_out < N) {
        /* (a state within 1e-9 of a bound may go either way: the batch may then stop there or
         * at a later state) */
        check(status == (first_failed < N ? RPS3_ERR_WORKSPACE : RPS3_OK) &&
                  (first_out_near ? first_failed >= first_out : first_failed == first_out),
              "%s batch: status %d, first_failed %lu, first state outside %lu", label, status,
              (unsigned long)first_failed, (unsigned long)first_out);
    } else {
        check(status == RPS3_OK && first_failed == N, "%s batch: status %d", label, status);
    }
    for (i = 0; i < N && i < first_failed; i++) {
        check(memcmp(batch + 3 * i, single + 3 * i, 3 * sizeof(double)) == 0,
              "%s batch row %lu differs from the single call", label, (unsigned long)i);
    }
    check(first_failed >= N || untouched(batch + 3 * first_failed, 3 * (N - first_failed)),
          "%s batch: rows from the failed one on are untouched", label);
    free(states);
    free(single);
    free(batch);
}

static void print_scan(const char *label, const scan_stats *st) {
    printf("workspace scan, %s: %ld states, %ld accepted, %ld refused (leg_length %ld, "
           "det_ja_ratio %ld, z %ld, beta %ld, gamma %ld), %ld within 1e-9 of a bound; max "
           "relative difference from the independent kinematics: leg length %.3g, det JA %.3g\n",
           label, st->states, st->accepted, st->refused, st->by_key[0], st->by_key[1],
           st->by_key[2], st->by_key[3], st->by_key[4], st->near_bound, st->max_len_err,
           st->max_det_err);
}

static void check_workspace(const rps3_params *paper, const rps3_params *h2) {
    static const double tilts[3][2] = {{0.0, 0.0}, {0.02, -0.03}, {-0.03, 0.03}};
    static const double range_tilts[3][2] = {{0.0, 0.0}, {-0.03, 0.0}, {0.0, 0.03}};
    scan_stats st_paper, st_wide, st_ranged, st_h2;
    rps3_params wide, ranged;
    int t;
    memset(&st_paper, 0, sizeof st_paper);
    memset(&st_wide, 0, sizeof st_wide);
    memset(&st_ranged, 0, sizeof st_ranged);
    memset(&st_h2, 0, sizeof st_h2);
    /* The paper robot: leg_length = [0.30, 0.60] refuses the poses long before the
     * singular one. */
    for (t = 0; t < 3; t++) {
        scan_workspace(paper, "paper", tilts[t][0], tilts[t][1], &st_paper);
    }
    /* Legs of 0.01 to 3 m: the det JA ratio refuses the poses near the singular one and the
     * other assembly branch below it (det JA changes sign). */
    wide = *paper;
    wide.limits.leg_length[0] = 0.01;
    wide.limits.leg_length[1] = 3.0;
    for (t = 0; t < 3; t++) {
        scan_workspace(&wide, "legs 0.01 to 3 m", tilts[t][0], tilts[t][1], &st_wide);
    }
    /* Coordinate ranges, checked before the legs. */
    ranged = *paper;
    ranged.limits.z[0] = 0.45;
    ranged.limits.z[1] = 0.58;
    ranged.limits.beta[0] = -0.025;
    ranged.limits.gamma[1] = 0.025;
    for (t = 0; t < 3; t++) {
        scan_workspace(&ranged, "z in [0.45, 0.58], beta >= -0.025, gamma <= 0.025",
                       range_tilts[t][0], range_tilts[t][1], &st_ranged);
    }
    /* h2 with the default limits of a file without [limits]. */
    scan_workspace(h2, "h2 (default limits)", 0.0, 0.0, &st_h2);
    print_scan("paper", &st_paper);
    print_scan("paper, legs 0.01 to 3 m", &st_wide);
    print_scan("paper, coordinate ranges", &st_ranged);
    print_scan("h2", &st_h2);
    check(st_paper.accepted > 500 && st_paper.by_key[0] > 2000,
          "the paper scan reaches both sides of limits.leg_length");
    check(st_wide.accepted > 1000 && st_wide.by_key[1] > 1000 && st_wide.by_key[0] > 10,
          "the wide-leg scan reaches limits.det_ja_ratio and limits.leg_length");
    check(st_ranged.by_key[2] > 100 && st_ranged.by_key[3] > 100 && st_ranged.by_key[4] > 100,
          "the ranged scan reaches limits.z, beta and gamma");
    check(st_h2.accepted > 100 && st_h2.refused > 100, "the h2 scan reaches both sides");
}

/* Field `i` of the flat limits layout (leg_length[2], z[2], beta[2], gamma[2], home[3],
 * det_ja_ratio). */
static void set_limit(rps3_limits *l, int i, double v) {
    if (i < 2) {
        l->leg_length[i] = v;
    } else if (i < 4) {
        l->z[i - 2] = v;
    } else if (i < 6) {
        l->beta[i - 4] = v;
    } else if (i < 8) {
        l->gamma[i - 6] = v;
    } else if (i < 11) {
        l->home[i - 8] = v;
    } else {
        l->det_ja_ratio = v;
    }
}

/* The limits in files, in validation, in the cheap check of the evaluation functions, and the
 * explain functions' pointer checks and messages. */
static void check_limits(const rps3_params *paper, const rps3_params *h2) {
    rps3_params p, q;
    char err[1024], path[8192], msg[256];
    double len[3], det_home, shortest, longest;
    static const double s[9] = {0.516, 0.01, 0.03, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    double f[3];
    int status, k;

    /* A file without [limits] (h2): leg_length = [0.5 x shortest, 2 x longest] leg at home,
     * no coordinate ranges, home (0.516, 0, 0), ratio 0.05. */
    pose_kinematics(h2, h2->limits.home, len, &det_home);
    shortest = fmin(len[0], fmin(len[1], len[2]));
    longest = fmax(len[0], fmax(len[1], len[2]));
    check(fabs(h2->limits.leg_length[0] - 0.5 * shortest) <= 1e-14 &&
              fabs(h2->limits.leg_length[1] - 2.0 * longest) <= 1e-14 &&
              h2->limits.z[0] == -INFINITY && h2->limits.z[1] == INFINITY &&
              h2->limits.gamma[0] == -INFINITY && h2->limits.home[0] == 0.516 &&
              h2->limits.det_ja_ratio == 0.05,
          "h2's default limits: leg_length [%.17g, %.17g] (legs at home %.17g .. %.17g)",
          h2->limits.leg_length[0], h2->limits.leg_length[1], shortest, longest);

    /* A file with every limit. */
    join(path, sizeof path, scratch, "limits.toml");
    {
        char text[4096];
        const char *paper_text =
            "gravity = [0.0, 0.0, -9.81]\n"
            "[platform]\nmass = 1821.55\n"
            "inertia = [[3760.0, 0.0, 0.0], [0.0, 840.0, -1070.0], [0.0, -1070.0, 3027.0]]\n"
            "external_force = [0.0, 0.0, 0.0]\nexternal_torque = [0.0, 0.0, 0.0]\n"
            "[cylinder]\nmass = 5.32\ncom_from_base = 0.17\n"
            "inertia_transverse = 0.048\ninertia_axial = 0.0028\n"
            "[piston]\nmass = 2.52\ncom_from_tip = 0.141\n"
            "inertia_transverse = 0.02\ninertia_axial = 0.0004\n"
            "[[leg]]\nbase = [0.0, -2.1, 1.336]\nplatform = [0.0, -2.1, 1.25]\n"
            "[[leg]]\nbase = [-0.208, 2.135, 0.03]\nplatform = [-0.208, 2.057, -0.056]\n"
            "[[leg]]\nbase = [0.208, 2.135, 0.03]\nplatform = [0.208, 2.057, -0.056]\n";
        snprintf(text, sizeof text,
                 "%s[limits]\nleg_length = [0.32, 0.58]\nz = [0.4, 0.6]\nbeta = [-0.1, 0.1]\n"
                 "home = [0.5, 0.01, 0.0]\ndet_ja_ratio = 0.2\n",
                 paper_text);
        check(write_file(path, text) == 0, "write %s", path);
        status = rps3_params_load(path, &p, err, sizeof err);
        check(status == RPS3_OK, "load limits.toml: %d %s", status, err);
        check(p.limits.leg_length[0] == 0.32 && p.limits.leg_length[1] == 0.58 &&
                  p.limits.z[0] == 0.4 && p.limits.z[1] == 0.6 && p.limits.beta[0] == -0.1 &&
                  p.limits.beta[1] == 0.1 && p.limits.gamma[0] == -INFINITY &&
                  p.limits.gamma[1] == INFINITY && p.limits.home[0] == 0.5 &&
                  p.limits.home[1] == 0.01 && p.limits.home[2] == 0.0 &&
                  p.limits.det_ja_ratio == 0.2,
              "limits.toml's limits in the struct");
        status = rps3_inverse_dynamics_explain(&p, (const double[]){0.39, 0.0, 0.0}, s + 3, s + 6,
                                               msg, sizeof msg);
        check(status == RPS3_ERR_WORKSPACE && strcmp(msg, "z = 0.39 m is below limits.z min 0.4 m") == 0,
              "z below its range: %d \"%s\"", status, msg);
        status = rps3_inverse_dynamics_explain(&p, (const double[]){0.5, 0.1000001, 0.0}, s + 3,
                                               s + 6, msg, sizeof msg);
        check(status == RPS3_ERR_WORKSPACE &&
                  strcmp(msg, "beta = 0.1000001 rad is above limits.beta max 0.1 rad") == 0,
              "beta above its range: %d \"%s\"", status, msg);
        /* An invalid [limits] table: the file's name, the key, the value. */
        snprintf(text, sizeof text, "%s[limits]\nleg_length = [0.6, 0.3]\ndet_ja_ratio = 2.0\n",
                 paper_text);
        check(write_file(path, text) == 0, "write %s", path);
        status = rps3_params_load(path, &q, err, sizeof err);
        check(status == RPS3_ERR_INVALID_PARAMS && contains(err, "limits.toml") &&
                  contains(err, "limits.leg_length[2] = 0.3") &&
                  contains(err, "limits.det_ja_ratio = 2"),
              "invalid limits in a file: %d \"%s\"", status, err);
    }

    /* Hand-edited limits: validation names the key; every evaluation function refuses. */
    {
        struct {
            const char *key;
            int field;
            double value;
        } edits[] = {{"limits.leg_length[1] = 0", 0, 0.0},
                     {"limits.leg_length[2] = inf", 1, INFINITY},
                     {"limits.leg_length[1] = NaN", 0, NAN},
                     {"limits.leg_length[2] = 0.2", 1, 0.2},
                     {"limits.z[1] = NaN", 2, NAN},
                     {"limits.z[2] = -inf", 3, -INFINITY},
                     {"limits.beta[1] = inf", 4, INFINITY},
                     {"limits.gamma[2] = NaN", 7, NAN},
                     {"limits.home[1] = NaN", 8, NAN},
                     {"limits.home[3] = inf", 10, INFINITY},
                     {"limits.det_ja_ratio = 0", 11, 0.0},
                     {"limits.det_ja_ratio = -0.05", 11, -0.05},
                     {"limits.det_ja_ratio = 1.5", 11, 1.5},
                     {"limits.det_ja_ratio = NaN", 11, NAN},
                     {"limits.home", 8, 0.0615}};
        size_t e;
        for (e = 0; e < sizeof edits / sizeof edits[0]; e++) {
            size_t first_failed = 99;
            double qdd[3];
            q = *paper;
            set_limit(&q.limits, edits[e].field, edits[e].value);
            status = rps3_params_validate(&q, err, sizeof err);
            check(status == RPS3_ERR_INVALID_PARAMS && contains(err, edits[e].key),
                  "validate with %s: %d \"%s\"", edits[e].key, status, err);
            fill(f, 3);
            check(rps3_inverse_dynamics(&q, s, s + 3, s + 6, f) == RPS3_ERR_INVALID_PARAMS &&
                      untouched(f, 3),
                  "inverse with %s", edits[e].key);
            check(rps3_forward_dynamics(&q, s, s + 3, f, qdd) == RPS3_ERR_INVALID_PARAMS,
                  "forward with %s", edits[e].key);
            check(rps3_inverse_dynamics_batch(&q, 1, s, f, &first_failed) ==
                          RPS3_ERR_INVALID_PARAMS &&
                      first_failed == 0,
                  "batch with %s", edits[e].key);
            status = rps3_inverse_dynamics_explain(&q, s, s + 3, s + 6, msg, sizeof msg);
            check(status == RPS3_ERR_INVALID_PARAMS && contains(msg, edits[e].key),
                  "explain with %s: %d \"%s\"", edits[e].key, status, msg);
        }
    }
    /* Valid edits: a one-sided range, ratio 1 at home itself. */
    q = *paper;
    q.limits.z[0] = 0.5;
    q.limits.det_ja_ratio = 1.0;
    check(rps3_params_validate(&q, err, sizeof err) == RPS3_OK, "one-sided z range: %s", err);
    status = rps3_inverse_dynamics_explain(&q, q.limits.home, s + 3, s + 6, msg, sizeof msg);
    check(status == RPS3_OK && msg[0] == '\0', "the home pose with ratio 1: %d \"%s\"", status,
          msg);

    /* The explain functions: pointers first (each named), then the same order as the
     * evaluation functions; messages truncated and terminated; NULL err allowed. */
    status = rps3_inverse_dynamics_explain(NULL, s, s + 3, s + 6, msg, sizeof msg);
    check(status == RPS3_ERR_NULL_POINTER && contains(msg, "p is NULL"), "explain(NULL p): \"%s\"",
          msg);
    status = rps3_inverse_dynamics_explain(paper, NULL, s + 3, s + 6, msg, sizeof msg);
    check(status == RPS3_ERR_NULL_POINTER && contains(msg, "q is NULL"), "explain(NULL q): \"%s\"",
          msg);
    status = rps3_inverse_dynamics_explain(paper, s, NULL, s + 6, msg, sizeof msg);
    check(status == RPS3_ERR_NULL_POINTER && contains(msg, "qd is NULL"),
          "explain(NULL qd): \"%s\"", msg);
    status = rps3_inverse_dynamics_explain(paper, s, s + 3, NULL, msg, sizeof msg);
    check(status == RPS3_ERR_NULL_POINTER && contains(msg, "qdd is NULL"),
          "explain(NULL qdd): \"%s\"", msg);
    status = rps3_forward_dynamics_explain(paper, s, s + 3, NULL, msg, sizeof msg);
    check(status == RPS3_ERR_NULL_POINTER && contains(msg, "force is NULL"),
          "forward explain(NULL force): \"%s\"", msg);
    check(rps3_inverse_dynamics_explain(paper, s, s + 3, s + 6, NULL, 0) == RPS3_OK,
          "explain with a NULL message buffer");
    check(rps3_inverse_dynamics_explain(paper, (const double[]){0.1, 0.0, 0.0}, s + 3, s + 6,
                                        NULL, 100) == RPS3_ERR_WORKSPACE,
          "explain with a NULL message buffer still returns the status");
    memset(msg, 'x', sizeof msg);
    status = rps3_inverse_dynamics_explain(paper, (const double[]){0.1, 0.0, 0.0}, s + 3, s + 6,
                                           msg, 8);
    check(status == RPS3_ERR_WORKSPACE && strcmp(msg, "leg 1 l") == 0 && msg[8] == 'x',
          "explain with err_len 8: \"%s\"", msg);
    memset(msg, 'x', sizeof msg);
    status = rps3_inverse_dynamics_explain(paper, s, s + 3, s + 6, msg, 0);
    check(status == RPS3_OK && msg[0] == 'x', "explain with err_len 0 writes nothing");
    {
        double bad[9];
        memcpy(bad, s, sizeof bad);
        bad[4] = NAN;
        status = rps3_inverse_dynamics_explain(paper, bad, bad + 3, bad + 6, msg, sizeof msg);
        check(status == RPS3_ERR_NON_FINITE_INPUT && strcmp(msg, "non-finite input: betad = NaN") == 0,
              "explain a NaN input: %d \"%s\"", status, msg);
        f[0] = 8600.0;
        f[1] = INFINITY;
        f[2] = 4700.0;
        status = rps3_forward_dynamics_explain(paper, s, s + 3, f, msg, sizeof msg);
        check(status == RPS3_ERR_NON_FINITE_INPUT && strcmp(msg, "non-finite input: F2 = inf") == 0,
              "forward explain an infinite force: %d \"%s\"", status, msg);
        bad[4] = 1e160;
        status = rps3_inverse_dynamics_explain(paper, bad, bad + 3, bad + 6, msg, sizeof msg);
        check(status == RPS3_ERR_NON_FINITE_OUTPUT && contains(msg, "not finite"),
              "explain overflowing forces: %d \"%s\"", status, msg);
    }
    for (k = 0; k < 3; k++) {
        /* A hand-edited physical parameter: the message is validation's. */
        q = *paper;
        q.piston.mass = -1.0 * k;
        status = rps3_inverse_dynamics_explain(&q, s, s + 3, s + 6, msg, sizeof msg);
        check(status == RPS3_ERR_INVALID_PARAMS && contains(msg, "piston.mass = ") &&
                  contains(msg, "mass > 0"),
              "explain with piston.mass = %d: %d \"%s\"", -k, status, msg);
    }
}

static void check_strings(void) {
    int codes[] = {RPS3_OK,
                   RPS3_ERR_NULL_POINTER,
                   RPS3_ERR_NON_FINITE_INPUT,
                   RPS3_ERR_SINGULAR_POSE,
                   RPS3_ERR_INVALID_PARAMS,
                   RPS3_ERR_IO,
                   RPS3_ERR_INTERNAL,
                   RPS3_ERR_LEG_LENGTH,
                   RPS3_ERR_SINGULAR_MASS,
                   RPS3_ERR_NON_FINITE_OUTPUT,
                   RPS3_ERR_BAD_ARGUMENT,
                   RPS3_ERR_WORKSPACE};
    size_t i, j, n = sizeof codes / sizeof codes[0];
    const char *v = rps3_version();
    check(v != NULL && v[0] >= '0' && v[0] <= '9' && strchr(v, '.') != NULL, "version \"%s\"",
          v ? v : "(null)");
    for (i = 0; i < n; i++) {
        const char *s = rps3_status_string(codes[i]);
        check(s != NULL && s[0] != '\0' && !contains(s, "unknown"), "status string of %d",
              codes[i]);
        for (j = 0; j < i; j++) {
            check(codes[i] != codes[j] && strcmp(s, rps3_status_string(codes[j])) != 0,
                  "codes %d and %d are distinct", codes[i], codes[j]);
        }
    }
    check(RPS3_OK == 0, "RPS3_OK is 0");
    check(contains(rps3_status_string(-7), "unknown") &&
              contains(rps3_status_string(1000), "unknown"),
          "unknown codes are described as unknown");
}

int main(int argc, char **argv) {
    rps3_params paper, h2;
    char path[8192], err[1024];
    case_set traj, rnd_paper, rnd_h2;
    int status;
    if (argc != 3) {
        fprintf(stderr, "usage: %s ROOT SCRATCH\n", argv[0]);
        return 2;
    }
    snprintf(root, sizeof root, "%s", argv[1]);
    snprintf(scratch, sizeof scratch, "%s", argv[2]);
    printf("librps3 %s\n", rps3_version());

    check_strings();
    check(rps3_params_paper(&paper) == RPS3_OK, "rps3_params_paper");
    check_params(&paper);
    join(path, sizeof path, root, "params/h2.toml");
    status = rps3_params_load(path, &h2, err, sizeof err);
    check(status == RPS3_OK, "load params/h2.toml: %d %s", status, err);

    if (load_cases(&traj, "paper trajectory", "paper_trajectory.csv", 1) != 0 ||
        load_cases(&rnd_paper, "random states, paper robot", "random_paper.csv", 0) != 0 ||
        load_cases(&rnd_h2, "random states, h2 robot", "random_h2.csv", 0) != 0) {
        puts("FAIL: cannot read the golden files");
        return 1;
    }
    traj.params = paper;
    rnd_paper.params = paper;
    rnd_h2.params = h2;
    check_golden(&traj);
    check_golden(&rnd_paper);
    check_golden(&rnd_h2);
    check_threads(&traj, &rnd_h2);
    check_eval_errors(&paper);
    check_limits(&paper, &h2);
    check_workspace(&paper, &h2);
    free_cases(&traj);
    free_cases(&rnd_paper);
    free_cases(&rnd_h2);

    printf("harness: %ld checks, %ld failures\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
