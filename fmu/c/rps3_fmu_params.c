/* The parameters of the rpsgen C FMU runtime: the embedded paper robot, the resources folder
 * (file: URIs, resources/params.txt, resources/model.txt), rps3-model's validation rules
 * (model/src/validate.rs, the rules of model/src/limits.rs) and the workspace check of
 * MODEL.md section 14 (rps3_model::Workspace::check), with the same messages as the Rust
 * crates. Part of the rpsgen C FMU runtime (fmu/c/); see rps3_fmu.h.
 *
 * Numbers. Messages print doubles as Rust does (`{}`, `{:?}`, `{:e}`: the shortest digits
 * that read back to the same double), and the resource file holds Rust's `{:?}` output. Both
 * directions avoid the locale's decimal point: digits are taken from printf's `%e` output by
 * skipping every character that is not a digit, and a number is read by checking its syntax
 * here and handing strtod a string of digits and an exponent without a decimal point
 * ("12345e-4"), which every locale reads the same way. The one assumption is that the
 * locale's strtod accepts that plain form (C99 7.20.1.3 requires it in every locale). */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rps3_fmu.h"

/* ---- messages ------------------------------------------------------------------------- */

static void append_v(char *msg, size_t size, const char *fmt, va_list ap)
{
    size_t len;
    if (msg == NULL || size == 0) {
        return;
    }
    msg[size - 1] = '\0';
    len = strlen(msg);
    if (len + 1 >= size) {
        return;
    }
    vsnprintf(msg + len, size - len, fmt, ap);
    msg[size - 1] = '\0';
}

static void append(char *msg, size_t size, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    append_v(msg, size, fmt, ap);
    va_end(ap);
}

static void set_msg(char *msg, size_t size, const char *fmt, ...)
{
    va_list ap;
    if (msg == NULL || size == 0) {
        return;
    }
    msg[0] = '\0';
    va_start(ap, fmt);
    append_v(msg, size, fmt, ap);
    va_end(ap);
}

/* ---- numbers -------------------------------------------------------------------------- */

static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

/* Digits kept for strtod: beyond 768 significant digits only whether any is nonzero can
 * change the rounding, and a trailing 1 records that. */
#define MAX_SIG_DIGITS 780

double rps3_decimal_to_f64(int negative, const char *digits, size_t n, long exp10)
{
    char buf[MAX_SIG_DIGITS + 40];
    size_t i = 0, k = 0;
    int sticky = 0;
    double v;
    while (i < n && digits[i] == '0') {
        i++;
    }
    if (i == n) {
        return negative ? -0.0 : 0.0;
    }
    if (negative) {
        buf[k++] = '-';
    }
    for (; i < n; i++) {
        if (k < MAX_SIG_DIGITS + (size_t)(negative ? 1 : 0)) {
            buf[k++] = digits[i];
        } else {
            if (digits[i] != '0') {
                sticky = 1;
            }
            if (exp10 < 1000000L) {
                exp10++;
            }
        }
    }
    if (sticky) {
        buf[k++] = '1';
        exp10--;
    }
    if (exp10 > 100000L) {
        exp10 = 100000L;
    }
    if (exp10 < -100000L) {
        exp10 = -100000L;
    }
    snprintf(buf + k, sizeof buf - k, "e%ld", exp10);
    v = strtod(buf, NULL);
    return v;
}

int rps3_parse_number(const char *s, size_t n, double *out)
{
    char digits[MAX_SIG_DIGITS + 8];
    size_t i = 0, nd = 0;
    int negative = 0, any = 0, sticky = 0;
    long exp10 = 0;
    if (n > 0 && (s[0] == '+' || s[0] == '-')) {
        negative = s[0] == '-';
        i = 1;
    }
    if (n - i == 3 && (memcmp(s + i, "inf", 3) == 0)) {
        *out = negative ? -INFINITY : INFINITY;
        return 1;
    }
    if (n - i == 3 && (memcmp(s + i, "NaN", 3) == 0 || memcmp(s + i, "nan", 3) == 0)) {
        *out = NAN;
        return 1;
    }
    for (; i < n && is_digit(s[i]); i++) {
        any = 1;
        if (nd < MAX_SIG_DIGITS) {
            if (nd > 0 || s[i] != '0') {
                digits[nd++] = s[i];
            }
        } else {
            sticky |= s[i] != '0';
            exp10++;
        }
    }
    if (i < n && s[i] == '.') {
        int frac = 0;
        for (i++; i < n && is_digit(s[i]); i++) {
            frac = 1;
            if (nd < MAX_SIG_DIGITS) {
                if (nd > 0 || s[i] != '0') {
                    digits[nd++] = s[i];
                }
                exp10--;
            } else {
                sticky |= s[i] != '0';
            }
        }
        if (!frac) {
            return 0;
        }
    }
    if (!any) {
        return 0;
    }
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        int eneg = 0, edig = 0;
        long e = 0;
        i++;
        if (i < n && (s[i] == '+' || s[i] == '-')) {
            eneg = s[i] == '-';
            i++;
        }
        for (; i < n && is_digit(s[i]); i++) {
            edig = 1;
            if (e < 100000000L) {
                e = e * 10 + (s[i] - '0');
            }
        }
        if (!edig) {
            return 0;
        }
        exp10 += eneg ? -e : e;
    }
    if (i != n) {
        return 0;
    }
    if (sticky && nd < sizeof digits) {
        digits[nd++] = '1';
        exp10--;
    }
    *out = rps3_decimal_to_f64(negative, digits, nd, exp10);
    return 1;
}

/* Whether digits[0..p] x 10^(e - p + 1) reads back to v. */
static int round_trips(double v, const char *digits, size_t p, int e)
{
    return rps3_decimal_to_f64(0, digits, p, (long)e - (long)(p - 1)) == v;
}

/* The shortest digits of a finite v > 0 that read back to v, as Rust's shortest formatting
 * chooses them (core::num::flt2dec): of the fewest digits, the ones nearest v, a tie
 * rounded up. digits[0..*n] has no trailing zeros; v = d.ddd x 10^*exp10. The exact
 * decimal expansion comes from printf (%.780e is exact for every double); only its digits
 * are read, so the locale's decimal point does not matter. */
static void shortest_digits(double v, char digits[24], size_t *n, int *exp10)
{
    char ex[840], all[800];
    size_t ne = 0, i = 0, p;
    int e = 0, eneg = 0;
    snprintf(ex, sizeof ex, "%.780e", v);
    for (; ex[i] != '\0' && ex[i] != 'e' && ex[i] != 'E'; i++) {
        if (is_digit(ex[i]) && ne < sizeof all) {
            all[ne++] = ex[i];
        }
    }
    if (ex[i] != '\0') {
        i++;
    }
    if (ex[i] == '-' || ex[i] == '+') {
        eneg = ex[i] == '-';
        i++;
    }
    for (; is_digit(ex[i]); i++) {
        e = e * 10 + (ex[i] - '0');
    }
    if (eneg) {
        e = -e;
    }
    for (p = 1; p <= 17; p++) {
        char down[24], up[24];
        int e_up = e, up_first, k;
        size_t j;
        memcpy(down, all, p);
        memcpy(up, all, p);
        for (k = (int)p - 1; k >= 0 && up[k] == '9'; k--) {
            up[k] = '0';
        }
        if (k < 0) {
            up[0] = '1';
            e_up = e + 1;
        } else {
            up[k]++;
        }
        /* The nearest: up when the rest is half a unit or more (ties up, as Rust). */
        up_first = p < ne && all[p] >= '5';
        for (k = 0; k < 2; k++) {
            int use_up = k == 0 ? up_first : !up_first;
            const char *d = use_up ? up : down;
            int ed = use_up ? e_up : e;
            if (round_trips(v, d, p, ed) || (p == 17 && k == 0)) {
                for (j = 0; j < p; j++) {
                    digits[j] = d[j];
                }
                while (p > 1 && digits[p - 1] == '0') {
                    p--;
                }
                *n = p;
                *exp10 = ed;
                return;
            }
        }
    }
}

const char *rps3_fmt_f64(char buf[RPS3_F64_BUF], double v, int style)
{
    char d[24];
    size_t n = 0, k = 0, i;
    int e = 0;
    int neg = signbit(v) != 0;
    if (isnan(v)) {
        strcpy(buf, "NaN");
        return buf;
    }
    if (isinf(v)) {
        strcpy(buf, neg ? "-inf" : "inf");
        return buf;
    }
    if (neg) {
        buf[k++] = '-';
        v = -v;
    }
    if (v == 0.0) {
        strcpy(buf + k, style == RPS3_FMT_DISPLAY ? "0" : style == RPS3_FMT_DEBUG ? "0.0" : "0e0");
        return buf;
    }
    shortest_digits(v, d, &n, &e);
    if (style == RPS3_FMT_EXP || (style == RPS3_FMT_DEBUG && (v < 1e-4 || v >= 1e16))) {
        buf[k++] = d[0];
        if (n > 1) {
            buf[k++] = '.';
            for (i = 1; i < n; i++) {
                buf[k++] = d[i];
            }
        }
        snprintf(buf + k, RPS3_F64_BUF - k, "e%d", e);
        return buf;
    }
    if (e < 0) {
        buf[k++] = '0';
        buf[k++] = '.';
        for (i = 0; i < (size_t)(-e - 1); i++) {
            buf[k++] = '0';
        }
        for (i = 0; i < n; i++) {
            buf[k++] = d[i];
        }
    } else if ((size_t)e >= n - 1) {
        for (i = 0; i < n; i++) {
            buf[k++] = d[i];
        }
        for (i = 0; i < (size_t)e - (n - 1); i++) {
            buf[k++] = '0';
        }
        if (style == RPS3_FMT_DEBUG) {
            buf[k++] = '.';
            buf[k++] = '0';
        }
    } else {
        for (i = 0; i < n; i++) {
            if (i == (size_t)e + 1) {
                buf[k++] = '.';
            }
            buf[k++] = d[i];
        }
    }
    buf[k] = '\0';
    return buf;
}

const char *rps3_fmt_debug_str(char *buf, size_t size, const char *s)
{
    size_t k = 0;
    if (size < 3) {
        if (size > 0) {
            buf[0] = '\0';
        }
        return buf;
    }
    buf[k++] = '"';
    for (; *s != '\0' && k + 12 < size; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') {
            buf[k++] = '\\';
            buf[k++] = (char)c;
        } else if (c == '\n') {
            buf[k++] = '\\';
            buf[k++] = 'n';
        } else if (c == '\r') {
            buf[k++] = '\\';
            buf[k++] = 'r';
        } else if (c == '\t') {
            buf[k++] = '\\';
            buf[k++] = 't';
        } else if (c < 0x20 || c == 0x7f) {
            k += (size_t)snprintf(buf + k, size - k, "\\u{%x}", (unsigned)c);
        } else {
            buf[k++] = (char)c;
        }
    }
    buf[k++] = '"';
    buf[k] = '\0';
    return buf;
}

/* ---- files ---------------------------------------------------------------------------- */

char *rps3_read_file(const fmi2CallbackFunctions *cb, const char *path, size_t *len,
                     int *err)
{
    FILE *f;
    char *buf = NULL;
    size_t cap = 0, n = 0;
    *err = 0;
    *len = 0;
    errno = 0;
    f = fopen(path, "rb");
    if (f == NULL) {
        *err = errno != 0 ? errno : ENOENT;
        return NULL;
    }
    for (;;) {
        size_t got;
        if (n + 1 >= cap) {
            size_t ncap = cap == 0 ? 4096 : 2 * cap;
            char *nbuf = (char *)rps3_alloc(cb, ncap, 1);
            if (nbuf == NULL) {
                rps3_free(cb, buf);
                fclose(f);
                *err = ENOMEM;
                return NULL;
            }
            if (buf != NULL) {
                memcpy(nbuf, buf, n);
                rps3_free(cb, buf);
            }
            buf = nbuf;
            cap = ncap;
        }
        errno = 0;
        got = fread(buf + n, 1, cap - 1 - n, f);
        n += got;
        if (got == 0) {
            if (ferror(f)) {
                *err = errno != 0 ? errno : EIO;
                rps3_free(cb, buf);
                fclose(f);
                return NULL;
            }
            break;
        }
    }
    fclose(f);
    buf[n] = '\0';
    *len = n;
    return buf;
}

void rps3_io_error(char *buf, size_t size, int err)
{
    set_msg(buf, size, "%s (os error %d)", strerror(err), err);
}

/* ---- the paper robot ------------------------------------------------------------------ */

void rps3_paper_params(rps3_param_set *out)
{
    /* rps3_model::PAPER_FLAT and PAPER_LIMITS (model/src/params.rs); a test compares. */
    static const double flat[RPS3_N_PARAMS] = {
        0.0, 0.0, -9.81,
        1821.55,
        3760.0, 0.0, 0.0, 0.0, 840.0, -1070.0, 0.0, -1070.0, 3027.0,
        0.0, 0.0, 0.0,
        0.0, 0.0, 0.0,
        5.32, 0.17, 0.048, 0.0028,
        2.52, 0.141, 0.02, 0.0004,
        0.0, -2.1, 1.336, 0.0, -2.1, 1.25,
        -0.208, 2.135, 0.03, -0.208, 2.057, -0.056,
        0.208, 2.135, 0.03, 0.208, 2.057, -0.056,
    };
    size_t i;
    memset(out, 0, sizeof *out);
    for (i = 0; i < RPS3_N_PARAMS; i++) {
        out->model[i] = flat[i];
    }
    out->limits[0] = 0.30;
    out->limits[1] = 0.60;
    for (i = 2; i < 8; i += 2) {
        out->limits[i] = -INFINITY;
        out->limits[i + 1] = INFINITY;
    }
    out->limits[8] = 0.516;
    out->limits[9] = 0.0;
    out->limits[10] = 0.0;
    out->limits[11] = 0.05;
    out->has_hydraulics = 0;
    out->has_supply = 0;
}

/* ---- kinematics ----------------------------------------------------------------------- */

/* m v, each row summed left to right as the Rust does. */
static void mul3(const double m[3][3], const double v[3], double out[3])
{
    int r;
    for (r = 0; r < 3; r++) {
        out[r] = m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2];
    }
}

void rps3_pose_kinematics(const double p[RPS3_N_PARAMS], const double q[3], double leg_len[3],
                          double *det_ja)
{
    /* rps3_model::home_pose (model/src/limits.rs), operation for operation. */
    double sb = sin(q[1]), cb = cos(q[1]);
    double sg = sin(q[2]), cg = cos(q[2]);
    double rot[3][3];
    double j2a[6][3];
    double ja[3][3];
    double tmp[3], x, y;
    const double *b1 = p + 30, *b2 = p + 36;
    int i, c, k;
    rot[0][0] = cb;
    rot[0][1] = sb * sg;
    rot[0][2] = sb * cg;
    rot[1][0] = 0.0;
    rot[1][1] = cg;
    rot[1][2] = -sg;
    rot[2][0] = -sb;
    rot[2][1] = cb * sg;
    rot[2][2] = cb * cg;
    mul3((const double(*)[3])rot, b1, tmp);
    x = p[27] - tmp[0];
    mul3((const double(*)[3])rot, b2, tmp);
    y = p[34] - tmp[1];
    j2a[0][0] = 0.0;
    j2a[0][1] = -(-sb * b1[0] + cb * sg * b1[1] + cb * cg * b1[2]);
    j2a[0][2] = -(sb * cg * b1[1] - sb * sg * b1[2]);
    j2a[1][0] = 0.0;
    j2a[1][1] = 0.0;
    j2a[1][2] = -(-sg * b2[1] - cg * b2[2]);
    j2a[2][0] = 1.0;
    j2a[2][1] = 0.0;
    j2a[2][2] = 0.0;
    j2a[3][0] = 0.0;
    j2a[3][1] = 0.0;
    j2a[3][2] = cb;
    j2a[4][0] = 0.0;
    j2a[4][1] = 1.0;
    j2a[4][2] = 0.0;
    j2a[5][0] = 0.0;
    j2a[5][1] = 0.0;
    j2a[5][2] = -sb;
    for (i = 0; i < 3; i++) {
        const double *a = p + 27 + 6 * i, *b = p + 30 + 6 * i;
        double r[3], big_l[3], s[3], rxs[3], row[6], len;
        mul3((const double(*)[3])rot, b, r);
        big_l[0] = x + r[0] - a[0];
        big_l[1] = y + r[1] - a[1];
        big_l[2] = q[0] + r[2] - a[2];
        len = sqrt(big_l[0] * big_l[0] + big_l[1] * big_l[1] + big_l[2] * big_l[2]);
        for (k = 0; k < 3; k++) {
            s[k] = big_l[k] / len;
        }
        rxs[0] = r[1] * s[2] - r[2] * s[1];
        rxs[1] = r[2] * s[0] - r[0] * s[2];
        rxs[2] = r[0] * s[1] - r[1] * s[0];
        row[0] = s[0];
        row[1] = s[1];
        row[2] = s[2];
        row[3] = rxs[0];
        row[4] = rxs[1];
        row[5] = rxs[2];
        for (c = 0; c < 3; c++) {
            /* Rust's f64 Sum starts from -0.0. */
            double acc = -0.0;
            for (k = 0; k < 6; k++) {
                acc += row[k] * j2a[k][c];
            }
            ja[i][c] = acc;
        }
        leg_len[i] = len;
    }
    *det_ja = ja[0][0] * (ja[1][1] * ja[2][2] - ja[1][2] * ja[2][1])
              - ja[0][1] * (ja[1][0] * ja[2][2] - ja[1][2] * ja[2][0])
              + ja[0][2] * (ja[1][0] * ja[2][1] - ja[1][1] * ja[2][0]);
}

/* ---- the workspace check -------------------------------------------------------------- */

rps3_result rps3_workspace_check(const rps3_params *p, const double q[3],
                                 const double leg_len[3], double det_ja, char *msg,
                                 size_t size)
{
    /* Workspace::check and WorkspaceError's Display (model/src/limits.rs). Every comparison
     * is written so that NaN fails it. */
    static const char *const coord[3] = {"z", "beta", "gamma"};
    static const char *const unit[3] = {"m", "rad", "rad"};
    const double *l = p->set.limits;
    char v[RPS3_F64_BUF], b[RPS3_F64_BUF];
    double ratio;
    int k;
    for (k = 0; k < 3; k++) {
        double lo = l[2 + 2 * k], hi = l[3 + 2 * k];
        if (!(q[k] >= lo)) {
            set_msg(msg, size, "%s = %s %s is below limits.%s min %s %s", coord[k],
                    rps3_fmt_f64(v, q[k], RPS3_FMT_DISPLAY), unit[k], coord[k],
                    rps3_fmt_f64(b, lo, RPS3_FMT_DISPLAY), unit[k]);
            return RPS3_DISCARD;
        }
        if (!(q[k] <= hi)) {
            set_msg(msg, size, "%s = %s %s is above limits.%s max %s %s", coord[k],
                    rps3_fmt_f64(v, q[k], RPS3_FMT_DISPLAY), unit[k], coord[k],
                    rps3_fmt_f64(b, hi, RPS3_FMT_DISPLAY), unit[k]);
            return RPS3_DISCARD;
        }
    }
    for (k = 0; k < 3; k++) {
        if (!(leg_len[k] >= l[0])) {
            set_msg(msg, size, "leg %d length %s m is below limits.leg_length min %s m", k + 1,
                    rps3_fmt_f64(v, leg_len[k], RPS3_FMT_DISPLAY),
                    rps3_fmt_f64(b, l[0], RPS3_FMT_DISPLAY));
            return RPS3_DISCARD;
        }
        if (!(leg_len[k] <= l[1])) {
            set_msg(msg, size, "leg %d length %s m is above limits.leg_length max %s m", k + 1,
                    rps3_fmt_f64(v, leg_len[k], RPS3_FMT_DISPLAY),
                    rps3_fmt_f64(b, l[1], RPS3_FMT_DISPLAY));
            return RPS3_DISCARD;
        }
    }
    ratio = det_ja / p->det_ja_home;
    if (!(ratio >= l[11])) {
        set_msg(msg, size,
                "det JA / det JA(home) = %s is below limits.det_ja_ratio %s (near a singular pose "
                "or on another assembly branch)",
                rps3_fmt_f64(v, ratio, RPS3_FMT_DISPLAY), rps3_fmt_f64(b, l[11], RPS3_FMT_DISPLAY));
        return RPS3_DISCARD;
    }
    if (msg != NULL && size > 0) {
        msg[0] = '\0';
    }
    return RPS3_OK;
}

/* ---- validation ----------------------------------------------------------------------- */

/* Relative tolerance of the inertia's symmetry, absolute tolerance (m) of the geometry
 * requirement, and the singularity threshold (rps3_model::SYMMETRY_TOL, GEOMETRY_TOL,
 * DET_JA_MIN; printed in the messages as "1e-9", "1e-12", "1e-6"). */
#define SYMMETRY_TOL 1e-9
#define GEOMETRY_TOL 1e-12
#define DET_JA_MIN 1e-6
#define FRAC_PI_3 1.04719755119659774615421446109316763

typedef struct {
    char *msg;
    size_t size;
    int n;
} checker;

/* One problem: "<key> = <value>: expected <what>", joined by "; " after "invalid
 * parameters: " (fmu/src/instance.rs `params`). */
static void fail(checker *c, const char *key, const char *value, const char *fmt, ...)
{
    va_list ap;
    append(c->msg, c->size, "%s%s = %s: expected ", c->n == 0 ? "invalid parameters: " : "; ", key,
           value);
    va_start(ap, fmt);
    append_v(c->msg, c->size, fmt, ap);
    va_end(ap);
    c->n++;
}

static void fail_num(checker *c, const char *key, double v, const char *expected)
{
    char b[RPS3_F64_BUF];
    fail(c, key, rps3_fmt_f64(b, v, RPS3_FMT_DISPLAY), "%s", expected);
}

static int finite_or_fail(checker *c, const char *key, double v)
{
    if (!isfinite(v)) {
        fail_num(c, key, v, "a finite number");
        return 0;
    }
    return 1;
}

static double clamp_unit(double v)
{
    /* f64::clamp(-1.0, 1.0): NaN stays NaN. */
    if (v < -1.0) {
        return -1.0;
    }
    if (v > 1.0) {
        return 1.0;
    }
    return v;
}

/* validate.rs symmetric_eigenvalues: ascending, only the upper triangle read. */
static void symmetric_eigenvalues(const double a[3][3], double e[3])
{
    double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    double q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
    double d[3], p, bm[3][3], det, phi, largest, smallest;
    int r, c;
    d[0] = a[0][0] - q;
    d[1] = a[1][1] - q;
    d[2] = a[2][2] - q;
    p = sqrt((d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + 2.0 * off) / 6.0);
    if (p == 0.0) {
        e[0] = e[1] = e[2] = q;
        return;
    }
    for (r = 0; r < 3; r++) {
        for (c = 0; c < 3; c++) {
            bm[r][c] = r == c ? d[r] / p : a[r < c ? r : c][r < c ? c : r] / p;
        }
    }
    det = bm[0][0] * (bm[1][1] * bm[2][2] - bm[1][2] * bm[1][2])
          - bm[0][1] * (bm[0][1] * bm[2][2] - bm[1][2] * bm[0][2])
          + bm[0][2] * (bm[0][1] * bm[1][2] - bm[1][1] * bm[0][2]);
    phi = acos(clamp_unit(det / 2.0)) / 3.0;
    largest = q + 2.0 * p * cos(phi);
    smallest = q + 2.0 * p * cos(phi + 2.0 * FRAC_PI_3);
    e[0] = smallest;
    e[1] = 3.0 * q - largest - smallest;
    e[2] = largest;
}

static void positive(checker *c, const char *key, double v)
{
    if (isfinite(v) && v <= 0.0) {
        fail_num(c, key, v, "a mass > 0");
    }
}

static void non_negative(checker *c, const char *key, double v, const char *what)
{
    char b[RPS3_F64_BUF];
    if (isfinite(v) && v < 0.0) {
        fail(c, key, rps3_fmt_f64(b, v, RPS3_FMT_DISPLAY), "%s >= 0", what);
    }
}

static void leg_parts(checker *c, const double *m)
{
    static const char *const part[2] = {"cylinder", "piston"};
    static const char *const com[2] = {"com_from_base", "com_from_tip"};
    char key[64], key2[64], b[RPS3_F64_BUF], b2[RPS3_F64_BUF];
    int k;
    for (k = 0; k < 2; k++) {
        const double *v = m + 19 + 4 * k; /* mass, com, transverse, axial */
        double ia = v[3], it = v[2];
        sprintf(key, "%s.mass", part[k]);
        positive(c, key, v[0]);
        sprintf(key, "%s.%s", part[k], com[k]);
        non_negative(c, key, v[1], "a centre-of-mass offset");
        sprintf(key, "%s.inertia_transverse", part[k]);
        non_negative(c, key, it, "an inertia");
        sprintf(key2, "%s.inertia_axial", part[k]);
        non_negative(c, key2, ia, "an inertia");
        if (isfinite(ia) && it >= 0.0 && isfinite(it) && ia > 2.0 * it) {
            fail(c, key2, rps3_fmt_f64(b, ia, RPS3_FMT_DISPLAY),
                 "<= 2 x %s = %s (a rigid axisymmetric body)", key,
                 rps3_fmt_f64(b2, 2.0 * it, RPS3_FMT_DISPLAY));
        }
    }
}

static void platform_inertia(checker *c, const double *flat)
{
    static const int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    double in[3][3], scale = 0.0, e[3];
    char shown[24 * RPS3_F64_BUF], b[RPS3_F64_BUF], b2[RPS3_F64_BUF], key[64];
    int r, s, k, symmetric = 1;
    for (r = 0; r < 3; r++) {
        for (s = 0; s < 3; s++) {
            in[r][s] = flat[4 + 3 * r + s];
            if (!isfinite(in[r][s])) {
                return; /* already reported element by element */
            }
        }
    }
    for (r = 0; r < 3; r++) {
        for (s = 0; s < 3; s++) {
            scale = fmax(scale, fabs(in[r][s]));
        }
    }
    for (k = 0; k < 3; k++) {
        r = pairs[k][0];
        s = pairs[k][1];
        if (fabs(in[r][s] - in[s][r]) > SYMMETRY_TOL * scale) {
            symmetric = 0;
            sprintf(key, "platform.inertia[%d,%d]", r + 1, s + 1);
            fail(c, key, rps3_fmt_f64(b, in[r][s], RPS3_FMT_DISPLAY),
                 "equal to platform.inertia[%d,%d] = %s (the inertia is symmetric, to 1e-9 "
                 "relative)",
                 s + 1, r + 1, rps3_fmt_f64(b2, in[s][r], RPS3_FMT_DISPLAY));
        }
    }
    if (!symmetric) {
        return;
    }
    symmetric_eigenvalues((const double(*)[3])in, e);
    if (e[0] > 0.0 && !(e[0] + e[1] < e[2] * (1.0 - 1e-12))) {
        return; /* the message below is made only for a failure */
    }
    /* "{i:?} (principal moments {e:?})" */
    shown[0] = '\0';
    append(shown, sizeof shown, "[");
    for (r = 0; r < 3; r++) {
        append(shown, sizeof shown, "%s[", r > 0 ? ", " : "");
        for (s = 0; s < 3; s++) {
            append(shown, sizeof shown, "%s%s", s > 0 ? ", " : "",
                   rps3_fmt_f64(b, in[r][s], RPS3_FMT_DEBUG));
        }
        append(shown, sizeof shown, "]");
    }
    append(shown, sizeof shown, "] (principal moments [");
    for (k = 0; k < 3; k++) {
        append(shown, sizeof shown, "%s%s", k > 0 ? ", " : "", rps3_fmt_f64(b, e[k], RPS3_FMT_DEBUG));
    }
    append(shown, sizeof shown, "])");
    if (e[0] <= 0.0) {
        fail(c, "platform.inertia", shown, "a positive definite matrix");
    } else {
        fail(c, "platform.inertia", shown,
             "principal moments that satisfy the triangle inequality (I1 + I2 >= I3)");
    }
}

static void geometry(checker *c, const double *m)
{
    /* leg[3] against leg[2]: base y, platform y, platform z (flat 40/34, 43/37, 44/38). */
    static const int idx[3][2] = {{40, 34}, {43, 37}, {44, 38}};
    static const char *const keys[3][2] = {
        {"leg[3].base[2]", "leg[2].base[2]"},
        {"leg[3].platform[2]", "leg[2].platform[2]"},
        {"leg[3].platform[3]", "leg[2].platform[3]"},
    };
    char b[RPS3_F64_BUF], b2[RPS3_F64_BUF];
    int k;
    for (k = 0; k < 3; k++) {
        double v = m[idx[k][0]], w = m[idx[k][1]];
        if (isfinite(v) && isfinite(w) && fabs(v - w) > GEOMETRY_TOL) {
            fail(c, keys[k][0], rps3_fmt_f64(b, v, RPS3_FMT_DISPLAY),
                 "equal to %s = %s within 1e-12 (MODEL.md section 1: legs 2 and 3 must be mirror "
                 "images, or the platform cannot keep alpha = 0)",
                 keys[k][1], rps3_fmt_f64(b2, w, RPS3_FMT_DISPLAY));
        }
    }
}

static void hydraulics(checker *c, const rps3_param_set *in)
{
    double bore = in->hydraulics[0], rod = in->hydraulics[1];
    char b[RPS3_F64_BUF], b2[RPS3_F64_BUF];
    int k;
    if (!(isfinite(bore) && bore > 0.0)) {
        fail_num(c, "hydraulics.bore_diameter", bore, "a finite diameter > 0 (m)");
    }
    if (!(isfinite(rod) && rod > 0.0)) {
        fail_num(c, "hydraulics.rod_diameter", rod, "a finite diameter > 0 (m)");
    } else if (isfinite(bore) && bore > 0.0 && rod >= bore) {
        fail(c, "hydraulics.rod_diameter", rps3_fmt_f64(b, rod, RPS3_FMT_DISPLAY),
             "< hydraulics.bore_diameter = %s (the rod fits in the bore)",
             rps3_fmt_f64(b2, bore, RPS3_FMT_DISPLAY));
    }
    for (k = 2; k < 4; k++) {
        double p = in->hydraulics[k];
        if (k == 3 && !in->has_supply) {
            continue;
        }
        if (!(isfinite(p) && p >= 0.0)) {
            fail_num(c, k == 2 ? "hydraulics.return_pressure" : "hydraulics.supply_pressure", p,
                     "a finite pressure >= 0 (Pa)");
        }
    }
}

/* The rules of the [limits] table (validate.rs `limits`, every limit given). Returns 1 with
 * det JA(home) when the limits hold; `physical_ok`: the other rules passed, so the home
 * pose's kinematics can be used. */
static int limits(checker *c, const rps3_param_set *in, int physical_ok, double *det_ja_home)
{
    static const char *const coord[3] = {"z", "beta", "gamma"};
    const double *l = in->limits;
    int n_before = c->n, ok, k, home_ok = 1;
    char b[RPS3_F64_BUF], b2[RPS3_F64_BUF], b3[RPS3_F64_BUF], b4[RPS3_F64_BUF];
    char shown[4 * RPS3_F64_BUF], value[6 * RPS3_F64_BUF], key[64], klo[64];
    double lo = l[0], hi = l[1], ratio = l[11], leg_len[3], det_ja;
    const double *home = l + 8;
    ok = finite_or_fail(c, "limits.leg_length[1]", lo);
    ok &= finite_or_fail(c, "limits.leg_length[2]", hi);
    if (ok && lo <= 0.0) {
        fail_num(c, "limits.leg_length[1]", lo, "a length > 0");
    } else if (ok && lo >= hi) {
        fail(c, "limits.leg_length[2]", rps3_fmt_f64(b, hi, RPS3_FMT_DISPLAY),
             "> limits.leg_length[1] = %s (min < max)", rps3_fmt_f64(b2, lo, RPS3_FMT_DISPLAY));
    }
    for (k = 0; k < 3; k++) {
        double rlo = l[2 + 2 * k], rhi = l[3 + 2 * k];
        sprintf(klo, "limits.%s[1]", coord[k]);
        sprintf(key, "limits.%s[2]", coord[k]);
        if (isnan(rlo) || rlo == INFINITY) {
            fail_num(c, klo, rlo, "a number or -inf (the lower bound)");
        } else if (isnan(rhi) || rhi == -INFINITY) {
            fail_num(c, key, rhi, "a number or +inf (the upper bound)");
        } else if (rlo >= rhi) {
            fail(c, key, rps3_fmt_f64(b, rhi, RPS3_FMT_DISPLAY), "> %s = %s (min < max)", klo,
                 rps3_fmt_f64(b2, rlo, RPS3_FMT_DISPLAY));
        }
    }
    if (finite_or_fail(c, "limits.det_ja_ratio", ratio) && !(ratio > 0.0 && ratio <= 1.0)) {
        fail_num(c, "limits.det_ja_ratio", ratio,
                 "a ratio in (0, 1]: det JA / det JA(home) must stay positive (same assembly "
                 "branch)");
    }
    for (k = 0; k < 3; k++) {
        sprintf(key, "limits.home[%d]", k + 1);
        home_ok &= finite_or_fail(c, key, home[k]);
    }
    if (!physical_ok || c->n > n_before || !home_ok) {
        return 0;
    }
    rps3_pose_kinematics(in->model, home, leg_len, &det_ja);
    /* The home pose as the messages show it, made only when one is written (the numbers'
     * formatting is most of the cost of a validation). */
#define RPS3_HOME_SHOWN()                                                                    \
    sprintf(shown, "[%s, %s, %s]", rps3_fmt_f64(b, home[0], RPS3_FMT_DISPLAY),               \
            rps3_fmt_f64(b2, home[1], RPS3_FMT_DISPLAY),                                      \
            rps3_fmt_f64(b3, home[2], RPS3_FMT_DISPLAY))
    if (!(fabs(det_ja) >= DET_JA_MIN)) {
        RPS3_HOME_SHOWN();
        fail(c, "limits.home", shown,
             "a pose away from singular poses (det JA(home) = %s m^2, below 1e-6)",
             rps3_fmt_f64(b, det_ja, RPS3_FMT_EXP));
        return 0;
    }
    for (k = 0; k < 3; k++) {
        double rlo = l[2 + 2 * k], rhi = l[3 + 2 * k];
        if (!(home[k] >= rlo && home[k] <= rhi)) {
            sprintf(key, "limits.home[%d]", k + 1);
            fail(c, key, rps3_fmt_f64(b, home[k], RPS3_FMT_DISPLAY),
                 "a home %s inside limits.%s = [%s, %s]", coord[k], coord[k],
                 rps3_fmt_f64(b2, rlo, RPS3_FMT_DISPLAY), rps3_fmt_f64(b3, rhi, RPS3_FMT_DISPLAY));
        }
    }
    for (k = 0; k < 3; k++) {
        if (!(leg_len[k] >= lo && leg_len[k] <= hi)) {
            RPS3_HOME_SHOWN();
            sprintf(value, "%s (leg %d length %s m)", shown, k + 1,
                    rps3_fmt_f64(b4, leg_len[k], RPS3_FMT_DISPLAY));
            fail(c, "limits.home", value,
                 "a home pose whose leg lengths lie inside limits.leg_length = [%s, %s] m",
                 rps3_fmt_f64(b2, lo, RPS3_FMT_DISPLAY), rps3_fmt_f64(b3, hi, RPS3_FMT_DISPLAY));
        }
    }
#undef RPS3_HOME_SHOWN
    if (c->n != n_before) {
        return 0;
    }
    *det_ja_home = det_ja;
    return 1;
}

rps3_result rps3_fmu_params_validate(const rps3_param_set *in, rps3_params *out, char *msg,
                                 size_t size)
{
    checker c;
    size_t i;
    int physical_ok;
    double det_ja_home = 0.0;
    char local[8];
    if (msg == NULL || size == 0) {
        msg = local;
        size = sizeof local;
    }
    msg[0] = '\0';
    c.msg = msg;
    c.size = size;
    c.n = 0;
    for (i = 0; i < RPS3_N_PARAMS; i++) {
        finite_or_fail(&c, rps3_param_names[i], in->model[i]);
    }
    positive(&c, "platform.mass", in->model[3]);
    leg_parts(&c, in->model);
    platform_inertia(&c, in->model);
    geometry(&c, in->model);
    if (in->has_hydraulics) {
        hydraulics(&c, in);
    }
    physical_ok = c.n == 0;
    if (!limits(&c, in, physical_ok, &det_ja_home) || c.n > 0) {
        return RPS3_ERROR;
    }
    if (out != NULL) {
        out->set = *in;
        if (!in->has_hydraulics) {
            out->set.has_supply = 0;
        }
        out->det_ja_home = det_ja_home;
        rps3_prepare_kernels(out);
    }
    return RPS3_OK;
}

void rps3_prepare_kernels(rps3_params *p)
{
    rps3_kernel_inverse_prepare(p->set.model, p->pre_inverse);
    rps3_kernel_forward_prepare(p->set.model, p->pre_forward);
    rps3_kernel_design_prepare(p->set.model, p->pre_design);
}

/* ---- the resources folder ------------------------------------------------------------- */

static int hex_digit(char ch)
{
    if (ch >= '0' && ch <= '9') {
        return ch - '0';
    }
    if (ch >= 'a' && ch <= 'f') {
        return ch - 'a' + 10;
    }
    if (ch >= 'A' && ch <= 'F') {
        return ch - 'A' + 10;
    }
    return -1;
}

/* Whether s[0..n] is UTF-8 (as Rust's String::from_utf8 requires). */
int rps3_is_utf8(const char *s, size_t n)
{
    size_t i = 0;
    while (i < n) {
        unsigned char c = (unsigned char)s[i];
        size_t k, len;
        unsigned long cp;
        if (c < 0x80) {
            i++;
            continue;
        } else if (c >= 0xc2 && c <= 0xdf) {
            len = 2;
            cp = c & 0x1f;
        } else if (c >= 0xe0 && c <= 0xef) {
            len = 3;
            cp = c & 0x0f;
        } else if (c >= 0xf0 && c <= 0xf4) {
            len = 4;
            cp = c & 0x07;
        } else {
            return 0;
        }
        if (i + len > n) {
            return 0;
        }
        for (k = 1; k < len; k++) {
            unsigned char d = (unsigned char)s[i + k];
            if ((d & 0xc0) != 0x80) {
                return 0;
            }
            cp = (cp << 6) | (d & 0x3f);
        }
        if ((len == 3 && (cp < 0x800 || (cp >= 0xd800 && cp <= 0xdfff))) ||
            (len == 4 && (cp < 0x10000 || cp > 0x10ffff))) {
            return 0;
        }
        i += len;
    }
    return 1;
}

char *rps3_path_of_uri(const fmi2CallbackFunctions *cb, const char *uri, char *msg,
                       size_t size)
{
    /* fmu/src/resources.rs path_of_uri: file:///p, file://localhost/p, file:/p, percent
     * decoded; on Windows /C:/dir is the drive path C:/dir. */
    const char *rest;
    char *out, q[RPS3_MSG_MAX / 4];
    size_t n, i, k = 0;
    if (strncmp(uri, "file://localhost/", 17) == 0) {
        rest = uri + 17;
    } else if (strncmp(uri, "file:///", 8) == 0) {
        rest = uri + 8;
    } else if (strncmp(uri, "file:/", 6) == 0) {
        rest = uri + 6;
    } else {
        set_msg(msg, size, "fmuResourceLocation %s: expected a file: URI",
                rps3_fmt_debug_str(q, sizeof q, uri));
        return NULL;
    }
    n = strlen(rest);
    out = (char *)rps3_alloc(cb, n + 2, 1);
    if (out == NULL) {
        set_msg(msg, size, "fmuResourceLocation: out of memory");
        return NULL;
    }
    out[k++] = '/';
    for (i = 0; i < n;) {
        if (rest[i] == '%') {
            /* u8::from_str_radix(h, 16) of the two bytes after '%' (a leading '+' is
             * accepted by it, and so here). Offsets count the leading '/'. */
            int hi = -1, lo = -1;
            if (i + 2 < n) {
                hi = rest[i + 1] == '+' ? 0 : hex_digit(rest[i + 1]);
                lo = hex_digit(rest[i + 2]);
            }
            if (hi < 0 || lo < 0) {
                set_msg(msg, size, "fmuResourceLocation %s: malformed percent escape at byte %lu",
                        rps3_fmt_debug_str(q, sizeof q, uri), (unsigned long)(i + 1));
                rps3_free(cb, out);
                return NULL;
            }
            out[k++] = (char)(hi * 16 + lo);
            i += 3;
        } else {
            out[k++] = rest[i++];
        }
    }
    out[k] = '\0';
    if (!rps3_is_utf8(out, k) || strlen(out) != k) {
        set_msg(msg, size, "fmuResourceLocation %s: not UTF-8 after decoding",
                rps3_fmt_debug_str(q, sizeof q, uri));
        rps3_free(cb, out);
        return NULL;
    }
#ifdef _WIN32
    if (k >= 3 && out[0] == '/' && out[2] == ':' &&
        ((out[1] >= 'A' && out[1] <= 'Z') || (out[1] >= 'a' && out[1] <= 'z'))) {
        memmove(out, out + 1, k);
    }
#endif
    return out;
}

char *rps3_path_join(const fmi2CallbackFunctions *cb, const char *dir, const char *name)
{
    size_t a = strlen(dir), b = strlen(name);
    int sep = a > 0 && dir[a - 1] != '/' && dir[a - 1] != '\\';
    char *out = (char *)rps3_alloc(cb, a + b + 2, 1);
    if (out == NULL) {
        return NULL;
    }
    memcpy(out, dir, a);
    if (sep) {
        out[a++] = '/';
    }
    memcpy(out + a, name, b + 1);
    return out;
}

/* The index of a params.txt key: 0..44 the model, 45..56 the limits, 57..60 hydraulics. */
static int key_index(const char *key, size_t n)
{
    int i;
    for (i = 0; i < RPS3_N_PARAMS + RPS3_N_LIMITS + RPS3_N_HYDRAULIC_PARAMS; i++) {
        const char *name = i < RPS3_N_PARAMS ? rps3_param_names[i]
                           : i < RPS3_N_PARAMS + RPS3_N_LIMITS
                               ? rps3_limit_names[i - RPS3_N_PARAMS]
                               : rps3_hydraulic_param_names[i - RPS3_N_PARAMS - RPS3_N_LIMITS];
        if (strlen(name) == n && memcmp(name, key, n) == 0) {
            return i;
        }
    }
    return -1;
}

#define N_KEYS (RPS3_N_PARAMS + RPS3_N_LIMITS + RPS3_N_HYDRAULIC_PARAMS)

static int is_space(char ch)
{
    return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\v' || ch == '\f';
}

static void problem(char *msg, size_t size, int *n, const char *fmt, ...)
{
    va_list ap;
    if (*n > 0) {
        append(msg, size, "; ");
    }
    va_start(ap, fmt);
    append_v(msg, size, fmt, ap);
    va_end(ap);
    (*n)++;
}

rps3_result rps3_params_txt_parse(const char *text, size_t len, const char *file,
                                  rps3_param_set *out, char *msg, size_t size)
{
    /* One "<key> <value>" per line; blank lines and lines starting with '#' are skipped.
     * Every parameter and limit exactly once; the hydraulic parameters optional (bore, rod
     * and return pressure together; the supply pressure only with them). */
    int line_of[N_KEYS];
    size_t pos = 0;
    int line = 0, n = 0, i;
    char b[RPS3_MSG_MAX / 8];
    memset(out, 0, sizeof *out);
    for (i = 0; i < N_KEYS; i++) {
        line_of[i] = 0;
    }
    msg[0] = '\0';
    while (pos < len) {
        size_t end = pos, k0, k1, v0, v1, e;
        int idx;
        double v;
        while (end < len && text[end] != '\n') {
            end++;
        }
        line++;
        e = end;
        while (e > pos && is_space(text[e - 1])) {
            e--;
        }
        k0 = pos;
        while (k0 < e && is_space(text[k0])) {
            k0++;
        }
        pos = end + 1;
        if (k0 == e || text[k0] == '#') {
            continue;
        }
        k1 = k0;
        while (k1 < e && !is_space(text[k1])) {
            k1++;
        }
        v0 = k1;
        while (v0 < e && is_space(text[v0])) {
            v0++;
        }
        v1 = v0;
        while (v1 < e && !is_space(text[v1])) {
            v1++;
        }
        if (v0 == e || v1 != e) {
            int shown = (int)((e - k0) < 200 ? (e - k0) : 200);
            problem(msg, size, &n, "%s:%d: expected \"<key> <value>\", found \"%.*s\"", file, line,
                    shown, text + k0);
            continue;
        }
        idx = key_index(text + k0, k1 - k0);
        if (idx < 0) {
            int shown = (int)((k1 - k0) < 200 ? (k1 - k0) : 200);
            problem(msg, size, &n, "%s:%d: unknown key %.*s", file, line, shown, text + k0);
            continue;
        }
        if (line_of[idx] != 0) {
            problem(msg, size, &n, "%s:%d: duplicate key %.*s (first on line %d)", file, line,
                    (int)(k1 - k0), text + k0, line_of[idx]);
            continue;
        }
        if (!rps3_parse_number(text + v0, v1 - v0, &v)) {
            int shown = (int)((v1 - v0) < 200 ? (v1 - v0) : 200);
            problem(msg, size, &n, "%s:%d: %.*s = %.*s: expected a number", file, line,
                    (int)(k1 - k0), text + k0, shown, text + v0);
            continue;
        }
        line_of[idx] = line;
        if (idx < RPS3_N_PARAMS) {
            out->model[idx] = v;
        } else if (idx < RPS3_N_PARAMS + RPS3_N_LIMITS) {
            out->limits[idx - RPS3_N_PARAMS] = v;
        } else {
            out->hydraulics[idx - RPS3_N_PARAMS - RPS3_N_LIMITS] = v;
        }
    }
    for (i = 0; i < RPS3_N_PARAMS + RPS3_N_LIMITS; i++) {
        if (line_of[i] == 0) {
            problem(msg, size, &n, "%s: missing key %s", file,
                    i < RPS3_N_PARAMS ? rps3_param_names[i] : rps3_limit_names[i - RPS3_N_PARAMS]);
        }
    }
    {
        const int *h = line_of + RPS3_N_PARAMS + RPS3_N_LIMITS;
        int given = (h[0] != 0) + (h[1] != 0) + (h[2] != 0);
        if ((given > 0 && given < 3) || (given == 0 && h[3] != 0)) {
            b[0] = '\0';
            for (i = 0; i < 3; i++) {
                if (h[i] == 0) {
                    append(b, sizeof b, "%s%s", b[0] != '\0' ? ", " : "",
                           rps3_hydraulic_param_names[i]);
                }
            }
            problem(msg, size, &n,
                    "%s: %s, %s and %s go together (the [hydraulics] table), missing %s", file,
                    rps3_hydraulic_param_names[0], rps3_hydraulic_param_names[1],
                    rps3_hydraulic_param_names[2], b);
        }
        out->has_hydraulics = given == 3;
        out->has_supply = given == 3 && h[3] != 0;
    }
    return n == 0 ? RPS3_OK : RPS3_ERROR;
}

/* resources.rs parse_model_record: one line "<modelIdentifier> <guid>". */
static rps3_result parse_model_record(const char *text, const char *shown, rps3_resources *out,
                                      char *msg, size_t size)
{
    const char *w[3];
    size_t wl[3];
    int nw = 0, kind;
    const char *p = text;
    char q[512];
    while (*p != '\0') {
        while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r' || *p == '\v' || *p == '\f') {
            p++;
        }
        if (*p == '\0') {
            break;
        }
        if (nw < 3) {
            w[nw] = p;
        }
        while (*p != '\0' && !(*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r' ||
                               *p == '\v' || *p == '\f')) {
            p++;
        }
        if (nw < 3) {
            wl[nw] = (size_t)(p - w[nw]);
        }
        nw++;
    }
    if (nw != 2) {
        set_msg(msg, size, "%s: expected one line \"<modelIdentifier> <guid>\"", shown);
        return RPS3_ERROR;
    }
    for (kind = 0; kind < 2; kind++) {
        const char *id = rps3_model_identifiers[kind];
        if (strlen(id) == wl[0] && memcmp(id, w[0], wl[0]) == 0) {
            break;
        }
    }
    if (kind == 2) {
        char id[256];
        size_t l = wl[0] < sizeof id - 1 ? wl[0] : sizeof id - 1;
        memcpy(id, w[0], l);
        id[l] = '\0';
        set_msg(msg, size, "%s: unknown modelIdentifier %s (expected %s or %s)", shown,
                rps3_fmt_debug_str(q, sizeof q, id), rps3_model_identifiers[0],
                rps3_model_identifiers[1]);
        return RPS3_ERROR;
    }
    if (wl[1] >= sizeof out->guid) {
        set_msg(msg, size, "%s: the GUID is longer than %lu characters", shown,
                (unsigned long)(sizeof out->guid - 1));
        return RPS3_ERROR;
    }
    out->has_record = 1;
    out->kind = kind;
    memcpy(out->guid, w[1], wl[1]);
    out->guid[wl[1]] = '\0';
    return RPS3_OK;
}

/* Whether a failed read means "no such file" (the Rust checks is_file() first). */
static int not_a_file(int err)
{
    return err == ENOENT
#ifdef ENOTDIR
           || err == ENOTDIR
#endif
#ifdef EISDIR
           || err == EISDIR
#endif
        ;
}

rps3_result rps3_resources_load(const fmi2CallbackFunctions *cb, const char *location,
                                rps3_resources *out, char *msg, size_t size)
{
    char *file = NULL, *text = NULL, *record = NULL;
    char err[256];
    size_t len = 0;
    int e = 0;
    rps3_param_set set;
    rps3_params checked;
    memset(out, 0, sizeof *out);
    rps3_paper_params(&out->params);
    if (msg != NULL && size > 0) {
        msg[0] = '\0';
    }
    if (location == NULL || location[0] == '\0') {
        set_msg(out->source, sizeof out->source, "the embedded paper robot (no fmuResourceLocation)");
        return RPS3_OK;
    }
    out->dir = rps3_path_of_uri(cb, location, msg, size);
    if (out->dir == NULL) {
        return RPS3_ERROR;
    }
    file = rps3_path_join(cb, out->dir, RPS3_PARAMS_TXT_FILE);
    if (file == NULL) {
        set_msg(msg, size, "resources: out of memory");
        goto fail;
    }
    text = rps3_read_file(cb, file, &len, &e);
    if (text == NULL) {
        if (not_a_file(e)) {
            set_msg(out->source, sizeof out->source, "the embedded paper robot (%s not found)", file);
            rps3_free(cb, file);
            return RPS3_OK;
        }
        rps3_io_error(err, sizeof err, e);
        set_msg(msg, size, "%s: cannot read: %s", file, err);
        goto fail;
    }
    if (rps3_params_txt_parse(text, len, file, &set, msg, size) != RPS3_OK) {
        goto fail;
    }
    if (rps3_fmu_params_validate(&set, &checked, msg, size) != RPS3_OK) {
        /* "<file>: invalid parameters: ..." */
        char *copy = rps3_strdup(cb, msg);
        if (copy != NULL) {
            set_msg(msg, size, "%s: %s", file, copy);
            rps3_free(cb, copy);
        }
        goto fail;
    }
    out->params = set;
    set_msg(out->source, sizeof out->source, "%s", file);
    rps3_free(cb, text);
    text = NULL;
    record = rps3_path_join(cb, out->dir, RPS3_MODEL_TXT_FILE);
    if (record == NULL) {
        set_msg(msg, size, "resources: out of memory");
        goto fail;
    }
    text = rps3_read_file(cb, record, &len, &e);
    if (text == NULL) {
        if (!not_a_file(e)) {
            rps3_io_error(err, sizeof err, e);
            set_msg(msg, size, "%s: cannot read: %s", record, err);
            goto fail;
        }
    } else if (parse_model_record(text, record, out, msg, size) != RPS3_OK) {
        goto fail;
    }
    rps3_free(cb, text);
    rps3_free(cb, record);
    rps3_free(cb, file);
    return RPS3_OK;
fail:
    rps3_free(cb, text);
    rps3_free(cb, record);
    rps3_free(cb, file);
    rps3_resources_free(cb, out);
    return RPS3_ERROR;
}

void rps3_resources_free(const fmi2CallbackFunctions *cb, rps3_resources *res)
{
    if (res == NULL) {
        return;
    }
    rps3_free(cb, res->dir);
    res->dir = NULL;
}
