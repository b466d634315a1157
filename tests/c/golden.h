/* golden.h: reading the golden CSV files of tests/golden/ and comparing against them;
 * shared by the librps3 harness (harness.c) and the standalone-kernel harness (kernel_harness.c). */
#ifndef RPS3_TESTS_GOLDEN_H
#define RPS3_TESTS_GOLDEN_H

#include <stddef.h>

#include "outputs.h"

/* The widest golden file: the index, the state and every output. */
#define GOLDEN_MAX_COLS (1 + RPS3_STATE_N + RPS3_OUT_N)

/* A numeric CSV table: one header line, then n_rows rows of n_cols numbers. */
typedef struct golden_table {
    char names[GOLDEN_MAX_COLS][32];
    size_t n_cols;
    size_t n_rows;
    double *values; /* row-major, n_rows * n_cols */
} golden_table;

/* Loads `path`; returns 0, or -1 after printing why (file, line, column) to stderr. */
int golden_load(const char *path, golden_table *t);
void golden_free(golden_table *t);
/* The index of the column named `name`, or -1 (and a message) if there is none. */
int golden_col(const golden_table *t, const char *name);
double golden_at(const golden_table *t, size_t row, int col);
/* The largest magnitude in a column. */
double golden_scale(const golden_table *t, int col);
/* The comparison of rps3-tests' csv::close: |got - want| <= rtol * max(|want|, 1e-3 * scale). */
int golden_close(double got, double want, double rtol, double scale);
/* The relative error golden_close bounds: |got - want| / max(|want|, 1e-3 * scale). */
double golden_rel_err(double got, double want, double scale);
/* The paper trajectory of MODEL.md section 8 at time t (the rows of paper_trajectory.csv). */
void golden_paper_state(double t, double s[RPS3_STATE_N]);

/* Check counters: every check increments `checks`; a failure prints and increments `failures`. */
extern long checks;
extern long failures;
/* Records one check; prints `what` with printf-style arguments when `ok` is false. */
void check(int ok, const char *what, ...);

#endif
