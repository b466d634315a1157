/* golden.c: see golden.h. Plain C99, no allocation beyond the table itself. */
#include "golden.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

long checks = 0;
long failures = 0;

void check(int ok, const char *what, ...) {
    va_list args;
    checks++;
    if (ok) {
        return;
    }
    failures++;
    if (failures <= 50) {
        fputs("FAIL: ", stdout);
        va_start(args, what);
        vprintf(what, args);
        va_end(args);
        fputc('\n', stdout);
    } else if (failures == 51) {
        puts("FAIL: (further failures not shown)");
    }
}

static char *read_all(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    char *buf = NULL;
    size_t cap = 0, n = 0;
    if (!f) {
        return NULL;
    }
    for (;;) {
        size_t got;
        if (n + 4096 + 1 > cap) {
            char *bigger;
            cap = cap ? 2 * cap : 65536;
            bigger = (char *)realloc(buf, cap);
            if (!bigger) {
                free(buf);
                fclose(f);
                return NULL;
            }
            buf = bigger;
        }
        got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
        if (got == 0) {
            break;
        }
    }
    fclose(f);
    buf[n] = '\0';
    *len = n;
    return buf;
}

int golden_load(const char *path, golden_table *t) {
    size_t len = 0, line = 1, cap_rows = 256;
    char *text = read_all(path, &len);
    char *p, *end;
    memset(t, 0, sizeof *t);
    if (!text) {
        fprintf(stderr, "%s: cannot read the golden file\n", path);
        return -1;
    }
    /* Header. */
    p = text;
    for (;;) {
        size_t k = 0;
        if (t->n_cols == GOLDEN_MAX_COLS) {
            fprintf(stderr, "%s:1: more than %d columns\n", path, GOLDEN_MAX_COLS);
            free(text);
            return -1;
        }
        while (*p && *p != ',' && *p != '\n' && *p != '\r' && k + 1 < sizeof t->names[0]) {
            t->names[t->n_cols][k++] = *p++;
        }
        t->names[t->n_cols][k] = '\0';
        t->n_cols++;
        if (*p == ',') {
            p++;
            continue;
        }
        break;
    }
    while (*p == '\r' || *p == '\n') {
        p++;
    }
    t->values = (double *)malloc(cap_rows * t->n_cols * sizeof(double));
    while (t->values && *p) {
        size_t c;
        line++;
        if (t->n_rows == cap_rows) {
            double *bigger;
            cap_rows *= 2;
            bigger = (double *)realloc(t->values, cap_rows * t->n_cols * sizeof(double));
            if (!bigger) {
                break;
            }
            t->values = bigger;
        }
        for (c = 0; c < t->n_cols; c++) {
            double v = strtod(p, &end);
            if (end == p || (c + 1 < t->n_cols && *end != ',') ||
                (c + 1 == t->n_cols && *end != '\n' && *end != '\r' && *end != '\0')) {
                fprintf(stderr, "%s:%lu:%lu: expected a number in column %s\n", path,
                        (unsigned long)line, (unsigned long)(c + 1), t->names[c]);
                free(text);
                golden_free(t);
                return -1;
            }
            t->values[t->n_rows * t->n_cols + c] = v;
            p = end + (*end == ',' ? 1 : 0);
        }
        while (*p == '\r' || *p == '\n') {
            p++;
        }
        t->n_rows++;
    }
    free(text);
    if (!t->values) {
        fprintf(stderr, "%s: out of memory\n", path);
        return -1;
    }
    return 0;
}

void golden_free(golden_table *t) {
    free(t->values);
    t->values = NULL;
    t->n_rows = 0;
}

int golden_col(const golden_table *t, const char *name) {
    size_t c;
    for (c = 0; c < t->n_cols; c++) {
        if (strcmp(t->names[c], name) == 0) {
            return (int)c;
        }
    }
    fprintf(stderr, "golden file has no column %s\n", name);
    return -1;
}

double golden_at(const golden_table *t, size_t row, int col) {
    return t->values[row * t->n_cols + (size_t)col];
}

double golden_scale(const golden_table *t, int col) {
    double m = 0.0;
    size_t r;
    for (r = 0; r < t->n_rows; r++) {
        double v = fabs(golden_at(t, r, col));
        if (v > m) {
            m = v;
        }
    }
    return m;
}

int golden_close(double got, double want, double rtol, double scale) {
    double floor = 1e-3 * scale;
    double ref = fabs(want) > floor ? fabs(want) : floor;
    return fabs(got - want) <= rtol * ref;
}

double golden_rel_err(double got, double want, double scale) {
    double floor = 1e-3 * scale;
    double ref = fabs(want) > floor ? fabs(want) : floor;
    return ref > 0.0 ? fabs(got - want) / ref : fabs(got - want);
}

void golden_paper_state(double t, double s[RPS3_STATE_N]) {
    s[RPS3_STATE_Z] = 0.516;
    s[RPS3_STATE_BETA] = 0.03 * sin(t);
    s[RPS3_STATE_GAMMA] = 0.03 * cos(t);
    s[RPS3_STATE_ZD] = 0.0;
    s[RPS3_STATE_BETAD] = 0.03 * cos(t);
    s[RPS3_STATE_GAMMAD] = -0.03 * sin(t);
    s[RPS3_STATE_ZDD] = 0.0;
    s[RPS3_STATE_BETADD] = -0.03 * sin(t);
    s[RPS3_STATE_GAMMADD] = -0.03 * cos(t);
}
