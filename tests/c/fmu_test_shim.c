/* Test-only support for the C FMU runtime's parameter and motion files
 * (tests/tests/c_fmu_checks.rs): the memory functions of rps3_fmi2.c on malloc-based
 * callbacks, and flat wrappers the Rust test calls through its FFI. Not shipped. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rps3_fmu.h"

void *rps3_alloc(const fmi2CallbackFunctions *cb, size_t n, size_t size)
{
    return cb->allocateMemory(n, size);
}

void rps3_free(const fmi2CallbackFunctions *cb, void *p)
{
    if (p != NULL) {
        cb->freeMemory(p);
    }
}

char *rps3_strdup(const fmi2CallbackFunctions *cb, const char *s)
{
    char *d;
    if (s == NULL) {
        return NULL;
    }
    d = (char *)rps3_alloc(cb, strlen(s) + 1, 1);
    if (d != NULL) {
        memcpy(d, s, strlen(s) + 1);
    }
    return d;
}

void rps3_msg(char *msg, size_t size, const char *fmt, ...)
{
    va_list ap;
    if (size == 0) {
        return;
    }
    va_start(ap, fmt);
    vsnprintf(msg, size, fmt, ap);
    va_end(ap);
}

void rps3_msg_append(char *msg, size_t size, const char *fmt, ...)
{
    va_list ap;
    size_t len = strlen(msg);
    if (len + 1 >= size) {
        return;
    }
    va_start(ap, fmt);
    vsnprintf(msg + len, size - len, fmt, ap);
    va_end(ap);
}

/* Counts live allocations, so that the test can check that nothing leaks. */
typedef struct {
    long live;
} counter;

static void *test_calloc(size_t n, size_t size)
{
    return calloc(n == 0 ? 1 : n, size == 0 ? 1 : size);
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)env;
    (void)name;
    (void)status;
    (void)category;
    (void)message;
}

static fmi2CallbackFunctions callbacks(void)
{
    fmi2CallbackFunctions cb;
    memset(&cb, 0, sizeof cb);
    cb.logger = logger;
    cb.allocateMemory = test_calloc;
    cb.freeMemory = free;
    return cb;
}

int rps3_test_validate(const double model[RPS3_N_PARAMS], const double limits[RPS3_N_LIMITS],
                       const double hydraulics[RPS3_N_HYDRAULIC_PARAMS], int has_hydraulics,
                       int has_supply, double *det_ja_home, char *msg, size_t size);
int rps3_test_validate(const double model[RPS3_N_PARAMS], const double limits[RPS3_N_LIMITS],
                       const double hydraulics[RPS3_N_HYDRAULIC_PARAMS], int has_hydraulics,
                       int has_supply, double *det_ja_home, char *msg, size_t size)
{
    rps3_param_set set;
    rps3_params p;
    int r;
    memcpy(set.model, model, sizeof set.model);
    memcpy(set.limits, limits, sizeof set.limits);
    memcpy(set.hydraulics, hydraulics, sizeof set.hydraulics);
    set.has_hydraulics = has_hydraulics;
    set.has_supply = has_supply;
    r = (int)rps3_fmu_params_validate(&set, &p, msg, size);
    *det_ja_home = r == RPS3_OK ? p.det_ja_home : 0.0;
    return r;
}

int rps3_test_workspace(const double model[RPS3_N_PARAMS], const double limits[RPS3_N_LIMITS],
                        double det_ja_home, const double q[3], const double leg_len[3],
                        double det_ja, char *msg, size_t size);
int rps3_test_workspace(const double model[RPS3_N_PARAMS], const double limits[RPS3_N_LIMITS],
                        double det_ja_home, const double q[3], const double leg_len[3],
                        double det_ja, char *msg, size_t size)
{
    rps3_params p;
    memset(&p, 0, sizeof p);
    memcpy(p.set.model, model, sizeof p.set.model);
    memcpy(p.set.limits, limits, sizeof p.set.limits);
    p.det_ja_home = det_ja_home;
    return (int)rps3_workspace_check(&p, q, leg_len, det_ja, msg, size);
}

void rps3_test_paper(double model[RPS3_N_PARAMS], double limits[RPS3_N_LIMITS], int *has_hydraulics);
void rps3_test_paper(double model[RPS3_N_PARAMS], double limits[RPS3_N_LIMITS], int *has_hydraulics)
{
    rps3_param_set set;
    rps3_paper_params(&set);
    memcpy(model, set.model, sizeof set.model);
    memcpy(limits, set.limits, sizeof set.limits);
    *has_hydraulics = set.has_hydraulics;
}

/* The resources folder: 0 ok (params, has_hydraulics, has_supply, record kind or -1, guid,
 * source, dir filled), else the message. */
int rps3_test_resources(const char *location, double model[RPS3_N_PARAMS],
                        double limits[RPS3_N_LIMITS], double hydraulics[RPS3_N_HYDRAULIC_PARAMS],
                        int flags[3], char *guid, char *source, char *dir, char *msg, size_t size);
int rps3_test_resources(const char *location, double model[RPS3_N_PARAMS],
                        double limits[RPS3_N_LIMITS], double hydraulics[RPS3_N_HYDRAULIC_PARAMS],
                        int flags[3], char *guid, char *source, char *dir, char *msg, size_t size)
{
    fmi2CallbackFunctions cb = callbacks();
    rps3_resources res;
    int r = (int)rps3_resources_load(&cb, location, &res, msg, size);
    if (r != RPS3_OK) {
        return r;
    }
    memcpy(model, res.params.model, sizeof res.params.model);
    memcpy(limits, res.params.limits, sizeof res.params.limits);
    memcpy(hydraulics, res.params.hydraulics, sizeof res.params.hydraulics);
    flags[0] = res.params.has_hydraulics;
    flags[1] = res.params.has_supply;
    flags[2] = res.has_record ? res.kind : -1;
    strcpy(guid, res.has_record ? res.guid : "");
    strcpy(source, res.source);
    strcpy(dir, res.dir != NULL ? res.dir : "");
    rps3_resources_free(&cb, &res);
    return 0;
}

int rps3_test_params_txt(const char *text, const char *file, double model[RPS3_N_PARAMS],
                         double limits[RPS3_N_LIMITS], double hydraulics[RPS3_N_HYDRAULIC_PARAMS],
                         int flags[2], char *msg, size_t size);
int rps3_test_params_txt(const char *text, const char *file, double model[RPS3_N_PARAMS],
                         double limits[RPS3_N_LIMITS], double hydraulics[RPS3_N_HYDRAULIC_PARAMS],
                         int flags[2], char *msg, size_t size)
{
    rps3_param_set set;
    int r = (int)rps3_params_txt_parse(text, strlen(text), file, &set, msg, size);
    memcpy(model, set.model, sizeof set.model);
    memcpy(limits, set.limits, sizeof set.limits);
    memcpy(hydraulics, set.hydraulics, sizeof set.hydraulics);
    flags[0] = set.has_hydraulics;
    flags[1] = set.has_supply;
    return r;
}

char *rps3_test_uri(const char *uri, char *msg, size_t size);
char *rps3_test_uri(const char *uri, char *msg, size_t size)
{
    fmi2CallbackFunctions cb = callbacks();
    return rps3_path_of_uri(&cb, uri, msg, size);
}

void rps3_test_free(void *p);
void rps3_test_free(void *p)
{
    free(p);
}

void rps3_test_fmt(double v, int style, char *out);
void rps3_test_fmt(double v, int style, char *out)
{
    char b[RPS3_F64_BUF];
    strcpy(out, rps3_fmt_f64(b, v, style));
}

/* Motion files: a parsed motion (NULL with msg), its waypoints and states. */
rps3_motion *rps3_test_motion_parse(const char *path, const char *text, char *msg, size_t size);
rps3_motion *rps3_test_motion_parse(const char *path, const char *text, char *msg, size_t size)
{
    fmi2CallbackFunctions cb = callbacks();
    return rps3_motion_parse(&cb, path, text, msg, size);
}

rps3_motion *rps3_test_motion_load(const char *dir, const char *name,
                                   const double model[RPS3_N_PARAMS],
                                   const double limits[RPS3_N_LIMITS], double det_ja_home,
                                   char *msg, size_t size);
rps3_motion *rps3_test_motion_load(const char *dir, const char *name,
                                   const double model[RPS3_N_PARAMS],
                                   const double limits[RPS3_N_LIMITS], double det_ja_home,
                                   char *msg, size_t size)
{
    fmi2CallbackFunctions cb = callbacks();
    rps3_params p;
    memset(&p, 0, sizeof p);
    memcpy(p.set.model, model, sizeof p.set.model);
    memcpy(p.set.limits, limits, sizeof p.set.limits);
    p.det_ja_home = det_ja_home;
    return rps3_motion_load(&cb, dir, name, &p, msg, size);
}

void rps3_test_motion_free(rps3_motion *m);
void rps3_test_motion_free(rps3_motion *m)
{
    fmi2CallbackFunctions cb = callbacks();
    rps3_motion_free(&cb, m);
}
