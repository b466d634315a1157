/* Motion files of the rpsgen C FMU runtime: the TOML waypoint files that
 * rps3_model::motion::Motion::parse reads (model/src/motion.rs), their profiles
 * (Motion::state, the same formulas operation for operation) and the workspace check of
 * every waypoint (fmu/src/model.rs LoadedMotion::load, check_waypoints). Part of the rpsgen
 * C FMU runtime (fmu/c/); see rps3_fmu.h.
 *
 * The reader is a TOML 1.1 parser (the spec of the Rust reader, toml 0.9) into a small tree (all of the syntax: comments, every
 * string form, integers in every base, floats, booleans, dates, arrays, inline tables,
 * [tables], [[arrays of tables]], dotted and quoted keys), followed by the walk that the
 * serde derive of motion.rs performs (FileRepr, WaypointRepr: unknown fields, missing
 * fields, types, the profile's variants), with its messages, then the rules of
 * Motion::parse with their messages. Errors of the walk name the position as the Rust does:
 * "<name>:<line>:<column>: <message>". Numbers are read without the locale (rps3_fmu.h
 * rps3_decimal_to_f64). Memory only through the importer's callbacks. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "rps3_fmu.h"

enum { PROFILE_QUINTIC = 0, PROFILE_CUBIC = 1, PROFILE_TRAPEZOID = 2 };

struct rps3_motion {
    char *path;
    char *text;
    int profile;
    int has_dt;
    double dt;
    size_t n;       /* waypoints */
    double *wp;     /* n x (t, z, beta, gamma) */
    double *tr;     /* trapezoid: (n - 1) x 3 x (a, ta) */
};

/* ---- messages ------------------------------------------------------------------------- */

static void vmsg(char *msg, size_t size, const char *fmt, va_list ap)
{
    if (msg == NULL || size == 0) {
        return;
    }
    vsnprintf(msg, size, fmt, ap);
    msg[size - 1] = '\0';
}

static void set_msg(char *msg, size_t size, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vmsg(msg, size, fmt, ap);
    va_end(ap);
}

static const char *num(char buf[RPS3_F64_BUF], double v)
{
    return rps3_fmt_f64(buf, v, RPS3_FMT_DISPLAY);
}

/* ---- the tree ------------------------------------------------------------------------- */

enum { T_STRING, T_INTEGER, T_FLOAT, T_BOOLEAN, T_DATETIME, T_ARRAY, T_TABLE };
/* How a table came to be: implicitly (a prefix of a header or dotted key), by its header, by
 * dotted keys, inline ({...}, closed). Arrays: literal or of tables ([[...]]). */
enum { TB_IMPLICIT, TB_HEADER, TB_DOTTED, TB_INLINE };
enum { AR_LITERAL, AR_TABLES };

typedef struct tnode tnode;
struct tnode {
    int type;
    int kind;
    size_t pos;           /* where the value (or the table's header) starts */
    size_t end;
    double f;
    long long i;
    int big;              /* an integer beyond i64 (s, slen: its text) */
    char *s;              /* strings; also the datetime's text */
    size_t slen;
    tnode **items;        /* array items, table values */
    char **keys;          /* table keys */
    size_t *key_pos;
    size_t *key_len;
    size_t n, cap;
};

/* All of a parse's memory: a chain of blocks, freed at once. */
typedef struct block {
    struct block *next;
} block;

typedef struct {
    const fmi2CallbackFunctions *cb;
    block *blocks;
    const char *text;
    size_t len;
    size_t pos;
    const char *name;
    char *msg;
    size_t size;
    int failed;
    int oom;
} parser;

static void *palloc(parser *p, size_t n)
{
    block *b;
    if (p->oom) {
        return NULL;
    }
    b = (block *)rps3_alloc(p->cb, 1, sizeof(block) + n + 16);
    if (b == NULL) {
        p->oom = 1;
        return NULL;
    }
    b->next = p->blocks;
    p->blocks = b;
    return (void *)((char *)b + ((sizeof(block) + 15) / 16) * 16);
}

static void pfree_all(parser *p)
{
    while (p->blocks != NULL) {
        block *b = p->blocks;
        p->blocks = b->next;
        rps3_free(p->cb, b);
    }
}

/* Line and column of a byte offset as motion.rs counts them (characters, 1-based). */
static void line_col(const char *text, size_t len, size_t off, size_t *line, size_t *col)
{
    size_t i, l = 1, c = 0;
    if (off > len) {
        off = len;
    }
    for (i = 0; i < off; i++) {
        if (text[i] == '\n') {
            l++;
            c = 0;
        } else if (((unsigned char)text[i] & 0xc0) != 0x80) {
            c++;
        }
    }
    *line = l;
    *col = c + 1;
}

static int error_at(parser *p, size_t off, const char *fmt, ...)
{
    va_list ap;
    size_t line, col, k;
    if (p->failed) {
        return 0;
    }
    p->failed = 1;
    line_col(p->text, p->len, off, &line, &col);
    set_msg(p->msg, p->size, "%s:%lu:%lu: ", p->name, (unsigned long)line, (unsigned long)col);
    k = strlen(p->msg);
    va_start(ap, fmt);
    vmsg(p->msg + k, p->size - k, fmt, ap);
    va_end(ap);
    return 0;
}

static tnode *new_node(parser *p, int type, int kind, size_t pos)
{
    tnode *n = (tnode *)palloc(p, sizeof(tnode));
    if (n == NULL) {
        return NULL;
    }
    memset(n, 0, sizeof *n);
    n->type = type;
    n->kind = kind;
    n->pos = pos;
    n->end = pos;
    return n;
}

static int grow(parser *p, tnode *t)
{
    size_t cap = t->cap == 0 ? 8 : 2 * t->cap;
    tnode **items = (tnode **)palloc(p, cap * sizeof(tnode *));
    char **keys = (char **)palloc(p, cap * sizeof(char *));
    size_t *kp = (size_t *)palloc(p, cap * sizeof(size_t));
    size_t *kl = (size_t *)palloc(p, cap * sizeof(size_t));
    if (items == NULL || keys == NULL || kp == NULL || kl == NULL) {
        return 0;
    }
    if (t->n > 0) {
        memcpy(items, t->items, t->n * sizeof(tnode *));
        if (t->keys != NULL) {
            memcpy(keys, t->keys, t->n * sizeof(char *));
            memcpy(kp, t->key_pos, t->n * sizeof(size_t));
            memcpy(kl, t->key_len, t->n * sizeof(size_t));
        }
    }
    t->items = items;
    t->keys = keys;
    t->key_pos = kp;
    t->key_len = kl;
    t->cap = cap;
    return 1;
}

static int push_item(parser *p, tnode *arr, tnode *v)
{
    if (arr->n == arr->cap && !grow(p, arr)) {
        return 0;
    }
    arr->items[arr->n++] = v;
    return 1;
}

static tnode *lookup(const tnode *t, const char *key, size_t klen)
{
    size_t i;
    for (i = 0; i < t->n; i++) {
        if (t->key_len[i] == klen && memcmp(t->keys[i], key, klen) == 0) {
            return t->items[i];
        }
    }
    return NULL;
}

static int insert(parser *p, tnode *t, const char *key, size_t klen, size_t kpos, tnode *v)
{
    if (t->n == t->cap && !grow(p, t)) {
        return 0;
    }
    t->keys[t->n] = (char *)key;
    t->key_len[t->n] = klen;
    t->key_pos[t->n] = kpos;
    t->items[t->n++] = v;
    return 1;
}

/* ---- the TOML syntax ------------------------------------------------------------------ */

static int at(const parser *p, size_t k)
{
    return p->pos + k < p->len ? (unsigned char)p->text[p->pos + k] : -1;
}

static void skip_ws(parser *p)
{
    while (p->pos < p->len && (p->text[p->pos] == ' ' || p->text[p->pos] == '\t')) {
        p->pos++;
    }
}

static int is_newline(const parser *p)
{
    return at(p, 0) == '\n' || (at(p, 0) == '\r' && at(p, 1) == '\n');
}

static void skip_newline(parser *p)
{
    p->pos += at(p, 0) == '\r' ? 2 : 1;
}

/* A comment up to the end of the line (not consuming the newline). */
static int skip_comment(parser *p)
{
    if (at(p, 0) != '#') {
        return 1;
    }
    while (p->pos < p->len && !is_newline(p)) {
        int c = at(p, 0);
        if ((c < 0x20 && c != '\t') || c == 0x7f) {
            return error_at(p, p->pos, "invalid comment character");
        }
        p->pos++;
    }
    return 1;
}

/* Whitespace, newlines and comments (inside arrays). */
static int skip_ws_comments_newlines(parser *p)
{
    for (;;) {
        skip_ws(p);
        if (at(p, 0) == '#') {
            if (!skip_comment(p)) {
                return 0;
            }
        } else if (is_newline(p)) {
            skip_newline(p);
        } else {
            return 1;
        }
    }
}

static int is_bare(int c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
}

static int is_digit(int c)
{
    return c >= '0' && c <= '9';
}

static int hexval(int c)
{
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    if (c >= 'A' && c <= 'F') {
        return c - 'A' + 10;
    }
    return -1;
}

/* A growing byte buffer in the parser's memory. */
typedef struct {
    char *b;
    size_t n, cap;
} sbuf;

static int sb_put(parser *p, sbuf *s, const char *bytes, size_t n)
{
    if (s->n + n + 1 > s->cap) {
        size_t cap = s->cap == 0 ? 64 : s->cap;
        char *nb;
        while (cap < s->n + n + 1) {
            cap *= 2;
        }
        nb = (char *)palloc(p, cap);
        if (nb == NULL) {
            return 0;
        }
        if (s->n > 0) {
            memcpy(nb, s->b, s->n);
        }
        s->b = nb;
        s->cap = cap;
    }
    memcpy(s->b + s->n, bytes, n);
    s->n += n;
    s->b[s->n] = '\0';
    return 1;
}

static int sb_utf8(parser *p, sbuf *s, unsigned long cp)
{
    char u[4];
    size_t n;
    if (cp < 0x80) {
        u[0] = (char)cp;
        n = 1;
    } else if (cp < 0x800) {
        u[0] = (char)(0xc0 | (cp >> 6));
        u[1] = (char)(0x80 | (cp & 0x3f));
        n = 2;
    } else if (cp < 0x10000) {
        u[0] = (char)(0xe0 | (cp >> 12));
        u[1] = (char)(0x80 | ((cp >> 6) & 0x3f));
        u[2] = (char)(0x80 | (cp & 0x3f));
        n = 3;
    } else {
        u[0] = (char)(0xf0 | (cp >> 18));
        u[1] = (char)(0x80 | ((cp >> 12) & 0x3f));
        u[2] = (char)(0x80 | ((cp >> 6) & 0x3f));
        u[3] = (char)(0x80 | (cp & 0x3f));
        n = 4;
    }
    return sb_put(p, s, u, n);
}

/* A string at p->pos (basic, literal, either multi-line), into out. */
static int parse_string(parser *p, sbuf *out, int allow_multiline)
{
    int q = at(p, 0);
    size_t start = p->pos;
    int multi = allow_multiline && at(p, 1) == q && at(p, 2) == q;
    out->n = 0;
    if (!sb_put(p, out, "", 0)) {
        return 0;
    }
    p->pos += multi ? 3 : 1;
    if (multi && is_newline(p)) {
        skip_newline(p); /* a newline right after the opening delimiter is trimmed */
    }
    for (;;) {
        int c = at(p, 0);
        if (c < 0) {
            return error_at(p, start, "invalid string: missing closing quote");
        }
        if (c == q) {
            if (!multi) {
                p->pos++;
                return 1;
            }
            if (at(p, 1) == q && at(p, 2) == q) {
                /* Up to two more quotes belong to the string ("""a"""" is a" + quote). */
                size_t extra = 0;
                while (extra < 2 && at(p, 3 + (int)extra) == q) {
                    extra++;
                }
                if (at(p, 3 + (int)extra) == q) {
                    return error_at(p, p->pos, "invalid string: too many quotes");
                }
                if (extra > 0 && !sb_put(p, out, p->text + p->pos, extra)) {
                    return 0;
                }
                p->pos += 3 + extra;
                return 1;
            }
            if (!sb_put(p, out, p->text + p->pos, 1)) {
                return 0;
            }
            p->pos++;
            continue;
        }
        if (c == '\n' || (c == '\r' && at(p, 1) == '\n')) {
            if (!multi) {
                return error_at(p, p->pos, "invalid basic string, expected `\"`");
            }
            if (!sb_put(p, out, "\n", 1)) {
                return 0;
            }
            skip_newline(p);
            continue;
        }
        if ((c < 0x20 && c != '\t') || c == 0x7f) {
            return error_at(p, p->pos, "invalid string: control character");
        }
        if (c == '\\' && q == '"') {
            int e = at(p, 1);
            size_t esc = p->pos;
            unsigned long cp = 0;
            int nhex = 0, k;
            p->pos += 2;
            switch (e) {
            case 'b': cp = 8; break;
            case 't': cp = 9; break;
            case 'n': cp = 10; break;
            case 'f': cp = 12; break;
            case 'r': cp = 13; break;
            case '"': cp = '"'; break;
            case '\\': cp = '\\'; break;
            case 'e': cp = 0x1b; break; /* TOML 1.1 */
            case 'x': nhex = 2; break;  /* TOML 1.1 */
            case 'u': nhex = 4; break;
            case 'U': nhex = 8; break;
            default:
                if (multi && (e == ' ' || e == '\t' || e == '\n' || e == '\r')) {
                    /* Line-ending backslash: whitespace up to the next non-blank is trimmed. */
                    size_t save;
                    p->pos--;
                    save = p->pos;
                    skip_ws(p);
                    if (!is_newline(p)) {
                        p->pos = save;
                        return error_at(p, esc, "invalid escape sequence");
                    }
                    for (;;) {
                        skip_ws(p);
                        if (is_newline(p)) {
                            skip_newline(p);
                        } else {
                            break;
                        }
                    }
                    continue;
                }
                return error_at(p, esc, "invalid escape sequence");
            }
            for (k = 0; k < nhex; k++) {
                int h = hexval(at(p, 0));
                if (h < 0) {
                    return error_at(p, esc, "invalid unicode escape");
                }
                cp = cp * 16 + (unsigned long)h;
                p->pos++;
            }
            if (cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) {
                return error_at(p, esc, "invalid unicode escape");
            }
            if (!sb_utf8(p, out, cp)) {
                return 0;
            }
            continue;
        }
        if (!sb_put(p, out, p->text + p->pos, 1)) {
            return 0;
        }
        p->pos++;
    }
}

/* One key (dotted parts), parts[k] with positions; at most 16 parts. */
#define MAX_KEY_PARTS 16
typedef struct {
    char *part[MAX_KEY_PARTS];
    size_t len[MAX_KEY_PARTS];
    size_t pos[MAX_KEY_PARTS];
    int n;
} key_path;

static int parse_key(parser *p, key_path *k)
{
    k->n = 0;
    for (;;) {
        int c = at(p, 0);
        size_t start = p->pos;
        if (k->n == MAX_KEY_PARTS) {
            return error_at(p, p->pos, "key with too many parts");
        }
        if (c == '"' || c == '\'') {
            sbuf s = {NULL, 0, 0};
            if (!parse_string(p, &s, 0)) {
                return 0;
            }
            k->part[k->n] = s.b;
            k->len[k->n] = s.n;
        } else if (c >= 0 && is_bare(c)) {
            char *s;
            while (p->pos < p->len && is_bare(at(p, 0))) {
                p->pos++;
            }
            s = (char *)palloc(p, p->pos - start + 1);
            if (s == NULL) {
                return 0;
            }
            memcpy(s, p->text + start, p->pos - start);
            s[p->pos - start] = '\0';
            k->part[k->n] = s;
            k->len[k->n] = p->pos - start;
        } else {
            return error_at(p, p->pos, "invalid key");
        }
        k->pos[k->n] = start;
        k->n++;
        skip_ws(p);
        if (at(p, 0) != '.') {
            return 1;
        }
        p->pos++;
        skip_ws(p);
    }
}

static tnode *parse_value(parser *p, int depth);

static int digits_with_underscores(parser *p, sbuf *digits, int (*ok)(int))
{
    /* One or more digits, single underscores between digits. */
    int prev_digit = 0;
    size_t start = p->pos;
    for (;;) {
        int c = at(p, 0);
        if (c >= 0 && ok(c)) {
            char ch = (char)c;
            if (digits != NULL && !sb_put(p, digits, &ch, 1)) {
                return 0;
            }
            prev_digit = 1;
            p->pos++;
        } else if (c == '_' && prev_digit && at(p, 1) >= 0 && ok(at(p, 1))) {
            prev_digit = 0;
            p->pos++;
        } else {
            break;
        }
    }
    if (p->pos == start) {
        return error_at(p, p->pos, "invalid number");
    }
    if (at(p, 0) == '_') {
        return error_at(p, p->pos, "`_` may only go between digits, expected nothing");
    }
    return 1;
}

static int ok_hex(int c)
{
    return hexval(c) >= 0;
}

static int ok_oct(int c)
{
    return c >= '0' && c <= '7';
}

static int ok_bin(int c)
{
    return c == '0' || c == '1';
}

static int ok_dec(int c)
{
    return is_digit(c);
}

/* The end of a value: what may follow a scalar. */
static int value_ends(const parser *p)
{
    int c = at(p, 0);
    return c < 0 || c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == ',' || c == ']' ||
           c == '}' || c == '#';
}

static int looks_like_date(const parser *p)
{
    return (is_digit(at(p, 0)) && is_digit(at(p, 1)) && is_digit(at(p, 2)) && is_digit(at(p, 3)) &&
            at(p, 4) == '-') ||
           (is_digit(at(p, 0)) && is_digit(at(p, 1)) && at(p, 2) == ':');
}

static tnode *parse_datetime(parser *p)
{
    size_t start = p->pos;
    tnode *n;
    /* Dates, times, offsets: checked for their characters only (no motion file key takes
     * one; the walk refuses the type). */
    while (p->pos < p->len) {
        int c = at(p, 0);
        if (is_digit(c) || c == '-' || c == ':' || c == '.' || c == 'T' || c == 't' || c == 'Z' ||
            c == 'z' || c == '+') {
            p->pos++;
        } else if (c == ' ' && is_digit(at(p, 1)) && is_digit(at(p, 2)) && at(p, 3) == ':') {
            p->pos++;
        } else {
            break;
        }
    }
    if (!value_ends(p)) {
        error_at(p, start, "invalid datetime");
        return NULL;
    }
    n = new_node(p, T_DATETIME, 0, start);
    if (n != NULL) {
        n->s = (char *)p->text + start;
        n->slen = p->pos - start;
        n->end = p->pos;
    }
    return n;
}

static tnode *parse_number(parser *p)
{
    size_t start = p->pos;
    int negative = 0, is_float = 0;
    sbuf digits = {NULL, 0, 0};
    long exp10 = 0;
    tnode *n;
    int c = at(p, 0);
    if (c == '+' || c == '-') {
        negative = c == '-';
        p->pos++;
    }
    if ((at(p, 0) == 'i' && at(p, 1) == 'n' && at(p, 2) == 'f') ||
        (at(p, 0) == 'n' && at(p, 1) == 'a' && at(p, 2) == 'n')) {
        int is_nan = at(p, 0) == 'n';
        p->pos += 3;
        if (!value_ends(p)) {
            error_at(p, start, "invalid number");
            return NULL;
        }
        n = new_node(p, T_FLOAT, 0, start);
        if (n != NULL) {
            n->f = is_nan ? (negative ? -NAN : NAN) : (negative ? -INFINITY : INFINITY);
            n->end = p->pos;
        }
        return n;
    }
    if (p->pos == start && at(p, 0) == '0' && (at(p, 1) == 'x' || at(p, 1) == 'o' || at(p, 1) == 'b')) {
        int base = at(p, 1) == 'x' ? 16 : at(p, 1) == 'o' ? 8 : 2;
        unsigned long long v = 0;
        size_t k;
        p->pos += 2;
        if (!digits_with_underscores(p, &digits, base == 16 ? ok_hex : base == 8 ? ok_oct : ok_bin)) {
            return NULL;
        }
        for (k = 0; k < digits.n; k++) {
            unsigned long long d = (unsigned long long)hexval(digits.b[k]);
            if (v > (9223372036854775807ULL - d) / (unsigned long long)base) {
                error_at(p, start, "integer number overflowed");
                return NULL;
            }
            v = v * (unsigned long long)base + d;
        }
        if (!value_ends(p)) {
            error_at(p, start, "invalid number");
            return NULL;
        }
        n = new_node(p, T_INTEGER, 0, start);
        if (n != NULL) {
            n->i = (long long)v;
            n->end = p->pos;
        }
        return n;
    }
    if (!is_digit(at(p, 0))) {
        error_at(p, start, "invalid number");
        return NULL;
    }
    if (at(p, 0) == '0' && (is_digit(at(p, 1)) || at(p, 1) == '_')) {
        error_at(p, start, "unexpected leading zero, expected nothing");
        return NULL;
    }
    if (!digits_with_underscores(p, &digits, ok_dec)) {
        return NULL;
    }
    if (at(p, 0) == '.') {
        size_t before;
        p->pos++;
        before = digits.n;
        if (!is_digit(at(p, 0))) {
            error_at(p, p->pos, "invalid fraction, expected digits");
            return NULL;
        }
        if (!digits_with_underscores(p, &digits, ok_dec)) {
            return NULL;
        }
        exp10 -= (long)(digits.n - before);
        is_float = 1;
    }
    if (at(p, 0) == 'e' || at(p, 0) == 'E') {
        int eneg = 0;
        sbuf ed = {NULL, 0, 0};
        long e = 0;
        size_t k;
        p->pos++;
        if (at(p, 0) == '+' || at(p, 0) == '-') {
            eneg = at(p, 0) == '-';
            p->pos++;
        }
        if (!is_digit(at(p, 0)) || !digits_with_underscores(p, &ed, ok_dec)) {
            p->failed = 0;
            error_at(p, start, "invalid floating-point number");
            return NULL;
        }
        for (k = 0; k < ed.n; k++) {
            if (e < 100000000L) {
                e = e * 10 + (ed.b[k] - '0');
            }
        }
        exp10 += eneg ? -e : e;
        is_float = 1;
    }
    if (!value_ends(p)) {
        error_at(p, start, "invalid number");
        return NULL;
    }
    n = new_node(p, is_float ? T_FLOAT : T_INTEGER, 0, start);
    if (n == NULL) {
        return NULL;
    }
    n->end = p->pos;
    if (is_float) {
        n->f = rps3_decimal_to_f64(negative, digits.b, digits.n, exp10);
        if (isinf(n->f)) {
            error_at(p, start, "floating-point number overflowed");
            return NULL;
        }
    } else {
        unsigned long long v = 0, lim = negative ? 9223372036854775808ULL : 9223372036854775807ULL;
        size_t k;
        for (k = 0; k < digits.n; k++) {
            unsigned long long d = (unsigned long long)(digits.b[k] - '0');
            if (v > (lim - d) / 10ULL) {
                /* Beyond i64: the Rust reader holds it as an i128, which f64 refuses. */
                n->big = 1;
                n->s = (char *)p->text + start;
                n->slen = p->pos - start;
                return n;
            }
            v = v * 10ULL + d;
        }
        if (negative) {
            n->i = v == 9223372036854775808ULL ? (-9223372036854775807LL - 1) : -(long long)v;
        } else {
            n->i = (long long)v;
        }
    }
    return n;
}

static int keyval_into(parser *p, tnode *table, int depth, int in_inline);

static tnode *parse_inline_table(parser *p, int depth)
{
    tnode *t = new_node(p, T_TABLE, TB_INLINE, p->pos);
    if (t == NULL) {
        return NULL;
    }
    /* TOML 1.1 (the spec the Rust reader follows): newlines, comments and a trailing comma
     * are allowed inside. */
    p->pos++;
    for (;;) {
        if (!skip_ws_comments_newlines(p)) {
            return NULL;
        }
        if (at(p, 0) == '}') {
            p->pos++;
            t->end = p->pos;
            return t;
        }
        if (!keyval_into(p, t, depth + 1, 1)) {
            return NULL;
        }
        if (!skip_ws_comments_newlines(p)) {
            return NULL;
        }
        if (at(p, 0) == ',') {
            p->pos++;
            continue;
        }
        if (at(p, 0) == '}') {
            p->pos++;
            t->end = p->pos;
            return t;
        }
        error_at(p, p->pos, "invalid inline table: expected `,` or `}`");
        return NULL;
    }
}

static tnode *parse_array(parser *p, int depth)
{
    tnode *a = new_node(p, T_ARRAY, AR_LITERAL, p->pos);
    if (a == NULL) {
        return NULL;
    }
    p->pos++;
    for (;;) {
        tnode *v;
        if (!skip_ws_comments_newlines(p)) {
            return NULL;
        }
        if (at(p, 0) == ']') {
            p->pos++;
            a->end = p->pos;
            return a;
        }
        v = parse_value(p, depth + 1);
        if (v == NULL || !push_item(p, a, v)) {
            return NULL;
        }
        if (!skip_ws_comments_newlines(p)) {
            return NULL;
        }
        if (at(p, 0) == ',') {
            p->pos++;
            continue;
        }
        if (at(p, 0) == ']') {
            p->pos++;
            a->end = p->pos;
            return a;
        }
        error_at(p, p->pos, "missing comma between array elements, expected `,`");
        return NULL;
    }
}

static tnode *parse_value(parser *p, int depth)
{
    int c = at(p, 0);
    if (depth > 64) {
        error_at(p, p->pos, "too deeply nested");
        return NULL;
    }
    if (c == '"' || c == '\'') {
        size_t start = p->pos;
        sbuf s = {NULL, 0, 0};
        tnode *n;
        if (!parse_string(p, &s, 1)) {
            return NULL;
        }
        n = new_node(p, T_STRING, 0, start);
        if (n != NULL) {
            n->s = s.b;
            n->slen = s.n;
            n->end = p->pos;
        }
        return n;
    }
    if (c == '[') {
        return parse_array(p, depth);
    }
    if (c == '{') {
        return parse_inline_table(p, depth);
    }
    if (c == 't' || c == 'f') {
        const char *word = c == 't' ? "true" : "false";
        size_t l = strlen(word);
        if (p->len - p->pos >= l && memcmp(p->text + p->pos, word, l) == 0) {
            size_t start = p->pos;
            tnode *n;
            p->pos += l;
            if (value_ends(p)) {
                n = new_node(p, T_BOOLEAN, 0, start);
                if (n != NULL) {
                    n->i = c == 't';
                    n->end = p->pos;
                }
                return n;
            }
            p->pos = start;
        }
        error_at(p, p->pos, "invalid boolean, expected `%s`", word);
        return NULL;
    }
    if (looks_like_date(p)) {
        return parse_datetime(p);
    }
    if (c == '+' || c == '-' || is_digit(c) || c == 'i' || c == 'n') {
        return parse_number(p);
    }
    if (c == '.') {
        error_at(p, p->pos, "invalid mantissa, expected digits");
        return NULL;
    }
    if (c == '=') {
        error_at(p, p->pos, "extra `=`, expected nothing");
        return NULL;
    }
    error_at(p, p->pos, "string values must be quoted, expected literal string");
    return NULL;
}

/* The table a dotted key's prefix names, from `t` (created as TB_DOTTED when absent). */
static tnode *descend(parser *p, tnode *t, const key_path *k, int upto, int dotted_kind)
{
    int i;
    for (i = 0; i < upto; i++) {
        tnode *next = lookup(t, k->part[i], k->len[i]);
        if (next == NULL) {
            next = new_node(p, T_TABLE, dotted_kind, k->pos[i]);
            if (next == NULL || !insert(p, t, k->part[i], k->len[i], k->pos[i], next)) {
                return NULL;
            }
        } else if (next->type == T_ARRAY && next->kind == AR_TABLES && dotted_kind == TB_IMPLICIT) {
            next = next->items[next->n - 1];
        } else if (next->type != T_TABLE || next->kind == TB_INLINE ||
                   (dotted_kind == TB_DOTTED && next->kind == TB_HEADER)) {
            error_at(p, k->pos[i], "duplicate key");
            return NULL;
        }
        t = next;
    }
    return t;
}

static int keyval_into(parser *p, tnode *table, int depth, int in_inline)
{
    key_path k;
    tnode *t, *v;
    if (!parse_key(p, &k)) {
        return 0;
    }
    if (at(p, 0) != '=') {
        return error_at(p, p->pos, "expected `.`, `=`");
    }
    p->pos++;
    skip_ws(p);
    if (is_newline(p) || at(p, 0) < 0 || at(p, 0) == '#') {
        return error_at(p, p->pos, "string values must be quoted, expected literal string");
    }
    t = descend(p, table, &k, k.n - 1, TB_DOTTED);
    if (t == NULL) {
        return 0;
    }
    (void)in_inline;
    v = parse_value(p, depth);
    if (v == NULL) {
        return 0;
    }
    if (lookup(t, k.part[k.n - 1], k.len[k.n - 1]) != NULL) {
        return error_at(p, k.pos[k.n - 1], "duplicate key");
    }
    return insert(p, t, k.part[k.n - 1], k.len[k.n - 1], k.pos[k.n - 1], v);
}

static int end_of_line(parser *p)
{
    skip_ws(p);
    if (!skip_comment(p)) {
        return 0;
    }
    if (p->pos >= p->len) {
        return 1;
    }
    if (!is_newline(p)) {
        return error_at(p, p->pos, "expected newline, `#`");
    }
    skip_newline(p);
    return 1;
}

static tnode *parse_document(parser *p)
{
    tnode *root = new_node(p, T_TABLE, TB_HEADER, 0);
    tnode *current = root;
    if (root == NULL) {
        return NULL;
    }
    /* A byte-order mark at the start is skipped, as the Rust reader does. */
    if (p->len >= 3 && memcmp(p->text, "\xef\xbb\xbf", 3) == 0) {
        p->pos = 3;
    }
    while (p->pos < p->len && !p->failed && !p->oom) {
        skip_ws(p);
        if (at(p, 0) == '#') {
            if (!end_of_line(p)) {
                return NULL;
            }
            continue;
        }
        if (is_newline(p)) {
            skip_newline(p);
            continue;
        }
        if (p->pos >= p->len) {
            break;
        }
        if (at(p, 0) == '[') {
            size_t hdr = p->pos;
            int array = at(p, 1) == '[';
            key_path k;
            tnode *parent, *existing, *t;
            p->pos += array ? 2 : 1;
            skip_ws(p);
            if (!parse_key(p, &k)) {
                return NULL;
            }
            if (at(p, 0) != ']' || (array && at(p, 1) != ']')) {
                error_at(p, p->pos, array ? "expected `.`, `]]`" : "expected `.`, `]`");
                return NULL;
            }
            p->pos += array ? 2 : 1;
            if (!end_of_line(p)) {
                return NULL;
            }
            parent = descend(p, root, &k, k.n - 1, TB_IMPLICIT);
            if (parent == NULL) {
                return NULL;
            }
            existing = lookup(parent, k.part[k.n - 1], k.len[k.n - 1]);
            if (array) {
                t = new_node(p, T_TABLE, TB_HEADER, hdr);
                if (t == NULL) {
                    return NULL;
                }
                if (existing == NULL) {
                    tnode *a = new_node(p, T_ARRAY, AR_TABLES, hdr);
                    if (a == NULL || !insert(p, parent, k.part[k.n - 1], k.len[k.n - 1], k.pos[k.n - 1], a) ||
                        !push_item(p, a, t)) {
                        return NULL;
                    }
                } else if (existing->type == T_ARRAY && existing->kind == AR_TABLES) {
                    if (!push_item(p, existing, t)) {
                        return NULL;
                    }
                } else {
                    error_at(p, k.pos[k.n - 1], "duplicate key");
                    return NULL;
                }
            } else {
                if (existing == NULL) {
                    t = new_node(p, T_TABLE, TB_HEADER, hdr);
                    if (t == NULL || !insert(p, parent, k.part[k.n - 1], k.len[k.n - 1], k.pos[k.n - 1], t)) {
                        return NULL;
                    }
                } else if (existing->type == T_TABLE && existing->kind == TB_IMPLICIT) {
                    t = existing;
                    t->kind = TB_HEADER;
                    t->pos = hdr;
                } else {
                    error_at(p, k.pos[k.n - 1], "duplicate key");
                    return NULL;
                }
            }
            current = t;
            continue;
        }
        if (!keyval_into(p, current, 0, 0) || !end_of_line(p)) {
            return NULL;
        }
    }
    if (p->failed || p->oom) {
        return NULL;
    }
    root->end = p->len;
    return root;
}

/* ---- the walk of motion.rs's serde derive --------------------------------------------- */

/* serde's Unexpected for a value ("invalid type: <this>, expected ..."). */
static const char *unexpected(char *buf, size_t size, const tnode *v)
{
    char b[RPS3_F64_BUF];
    switch (v->type) {
    case T_STRING: {
        char q[512];
        snprintf(buf, size, "string %s", rps3_fmt_debug_str(q, sizeof q, v->s));
        break;
    }
    case T_INTEGER:
        if (v->big) {
            size_t skip = v->s[0] == '+' ? 1 : 0;
            size_t len = v->slen - skip < 200 ? v->slen - skip : 200;
            snprintf(buf, size, "integer `%.*s` as i128", (int)len, v->s + skip);
        } else {
            snprintf(buf, size, "integer `%lld`", v->i);
        }
        break;
    case T_FLOAT:
        snprintf(buf, size, "floating point `%s`", rps3_fmt_f64(b, v->f, RPS3_FMT_DEBUG));
        break;
    case T_BOOLEAN:
        snprintf(buf, size, "boolean `%s`", v->i ? "true" : "false");
        break;
    case T_DATETIME:
        snprintf(buf, size, "map");
        break;
    case T_ARRAY:
        snprintf(buf, size, "sequence");
        break;
    default:
        snprintf(buf, size, "map");
        break;
    }
    return buf;
}

static int want_f64(parser *p, const tnode *v, double *out)
{
    char u[640];
    if (v->type == T_FLOAT) {
        *out = v->f;
        return 1;
    }
    if (v->type == T_INTEGER && !v->big) {
        *out = (double)v->i;
        return 1;
    }
    return error_at(p, v->pos, "invalid type: %s, expected f64", unexpected(u, sizeof u, v));
}

typedef struct {
    int profile;
    int has_acc;
    double acc[3];
    int has_dt;
    double dt;
    size_t n_waypoints;
    double *waypoints;      /* n_waypoints x (t, z, beta, gamma), in the parser's memory */
} file_repr;

static int walk_waypoint(parser *p, const tnode *t, double w[4])
{
    static const char *const fields[4] = {"t", "z", "beta", "gamma"};
    int seen[4] = {0, 0, 0, 0};
    size_t i;
    int k;
    char u[640];
    if (t->type != T_TABLE) {
        return error_at(p, t->pos, "invalid type: %s, expected struct WaypointRepr",
                        unexpected(u, sizeof u, t));
    }
    for (i = 0; i < t->n; i++) {
        for (k = 0; k < 4; k++) {
            if (strlen(fields[k]) == t->key_len[i] && memcmp(fields[k], t->keys[i], t->key_len[i]) == 0) {
                break;
            }
        }
        if (k == 4) {
            return error_at(p, t->key_pos[i],
                            "unknown field `%s`, expected one of `t`, `z`, `beta`, `gamma`",
                            t->keys[i]);
        }
        if (!want_f64(p, t->items[i], &w[k])) {
            return 0;
        }
        seen[k] = 1;
    }
    for (k = 0; k < 4; k++) {
        if (!seen[k]) {
            return error_at(p, t->pos, "missing field `%s`", fields[k]);
        }
    }
    return 1;
}

static int walk_file(parser *p, const tnode *root, file_repr *f)
{
    static const char *const fields[4] = {"profile", "max_acceleration", "dt", "waypoint"};
    static const char *const variants[3] = {"quintic", "cubic", "trapezoid"};
    size_t i;
    int k;
    char u[640];
    f->profile = PROFILE_QUINTIC;
    f->has_acc = 0;
    f->has_dt = 0;
    f->waypoints = NULL;
    f->n_waypoints = 0;
    for (i = 0; i < root->n; i++) {
        const tnode *v = root->items[i];
        for (k = 0; k < 4; k++) {
            if (strlen(fields[k]) == root->key_len[i] && memcmp(fields[k], root->keys[i], root->key_len[i]) == 0) {
                break;
            }
        }
        switch (k) {
        case 0: {
            int j;
            if (v->type != T_STRING) {
                (void)u;
                return error_at(p, v->pos, "wanted string or table");
            }
            for (j = 0; j < 3; j++) {
                if (strlen(variants[j]) == v->slen && memcmp(variants[j], v->s, v->slen) == 0) {
                    break;
                }
            }
            if (j == 3) {
                return error_at(p, v->pos,
                                "unknown variant `%s`, expected one of `quintic`, `cubic`, `trapezoid`",
                                v->s);
            }
            f->profile = j;
            break;
        }
        case 1: {
            size_t j;
            if (v->type != T_ARRAY) {
                return error_at(p, v->pos, "invalid type: %s, expected an array of length 3",
                                unexpected(u, sizeof u, v));
            }
            for (j = 0; j < v->n && j < 3; j++) {
                if (!want_f64(p, v->items[j], &f->acc[j])) {
                    return 0;
                }
            }
            /* serde's [f64; 3] reads three elements and ignores more (as toml 0.9 hands
             * them over). */
            if (v->n < 3) {
                return error_at(p, v->pos, "invalid length %lu, expected an array of length 3",
                                (unsigned long)v->n);
            }
            f->has_acc = 1;
            break;
        }
        case 2:
            if (!want_f64(p, v, &f->dt)) {
                return 0;
            }
            f->has_dt = 1;
            break;
        case 3: {
            size_t j;
            if (v->type != T_ARRAY) {
                return error_at(p, v->pos, "invalid type: %s, expected a sequence",
                                unexpected(u, sizeof u, v));
            }
            f->waypoints = (double *)palloc(p, (v->n > 0 ? 4 * v->n : 1) * sizeof(double));
            if (f->waypoints == NULL) {
                return 0;
            }
            for (j = 0; j < v->n; j++) {
                if (!walk_waypoint(p, v->items[j], f->waypoints + 4 * j)) {
                    return 0;
                }
            }
            f->n_waypoints = v->n;
            break;
        }
        default:
            return error_at(p, root->key_pos[i],
                            "unknown field `%s`, expected one of `profile`, `max_acceleration`, "
                            "`dt`, `waypoint`",
                            root->keys[i]);
        }
    }
    if (f->waypoints == NULL) {
        return error_at(p, 0, "missing field `waypoint`");
    }
    return 1;
}

/* ---- Motion::parse -------------------------------------------------------------------- */

static char *dup_n(const fmi2CallbackFunctions *cb, const char *s, size_t n)
{
    char *d = (char *)rps3_alloc(cb, n + 1, 1);
    if (d != NULL) {
        memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

void rps3_motion_free(const fmi2CallbackFunctions *cb, rps3_motion *m)
{
    if (m == NULL) {
        return;
    }
    rps3_free(cb, m->path);
    rps3_free(cb, m->text);
    rps3_free(cb, m->wp);
    rps3_free(cb, m->tr);
    rps3_free(cb, m);
}

static const char *const COORDS[3] = {"z", "beta", "gamma"};

/* motion.rs trapezoid_segments. */
static int trapezoid_segments(rps3_motion *m, const double acc[3], const char *name, char *msg,
                              size_t size)
{
    size_t seg;
    int k;
    for (seg = 0; seg + 1 < m->n; seg++) {
        const double *w0 = m->wp + 4 * seg, *w1 = m->wp + 4 * (seg + 1);
        double big_t = w1[0] - w0[0];
        for (k = 0; k < 3; k++) {
            double d = w1[1 + k] - w0[1 + k], need, ta;
            double *tr = m->tr + 6 * seg + 2 * k;
            tr[0] = 0.0;
            tr[1] = 0.0;
            if (d == 0.0) {
                continue;
            }
            need = 4.0 * fabs(d) / (big_t * big_t);
            if (acc[k] < need) {
                char a[RPS3_F64_BUF], b[RPS3_F64_BUF], c[RPS3_F64_BUF], e[RPS3_F64_BUF],
                    f[RPS3_F64_BUF], g[RPS3_F64_BUF];
                set_msg(msg, size,
                        "%s: waypoint[%lu] to waypoint[%lu] (t = %s to %s s): %s moves by %s in %s s, "
                        "which needs max_acceleration (%s) >= %s (given %s)",
                        name, (unsigned long)(seg + 1), (unsigned long)(seg + 2), num(a, w0[0]),
                        num(b, w1[0]), COORDS[k], num(c, d), num(e, big_t), COORDS[k], num(f, need),
                        num(g, acc[k]));
                return 0;
            }
            ta = 0.5 * big_t - sqrt(fmax(0.25 * big_t * big_t - fabs(d) / acc[k], 0.0));
            tr[0] = copysign(acc[k], d);
            tr[1] = ta;
        }
    }
    return 1;
}

rps3_motion *rps3_motion_parse(const fmi2CallbackFunctions *cb, const char *path,
                               const char *text, char *msg, size_t size)
{
    parser p;
    tnode *root;
    file_repr f;
    rps3_motion *m = NULL;
    const char *name = path != NULL ? path : "";
    size_t i, n;
    char a[RPS3_F64_BUF], b[RPS3_F64_BUF];
    if (msg != NULL && size > 0) {
        msg[0] = '\0';
    }
    if (text == NULL) {
        set_msg(msg, size, "%s: no motion text", name);
        return NULL;
    }
    memset(&p, 0, sizeof p);
    p.cb = cb;
    p.text = text;
    p.len = strlen(text);
    p.name = name;
    p.msg = msg;
    p.size = size;
    root = parse_document(&p);
    if (root == NULL || !walk_file(&p, root, &f)) {
        if (p.oom) {
            set_msg(msg, size, "%s: out of memory", name);
        }
        pfree_all(&p);
        return NULL;
    }
    n = f.n_waypoints;
    m = (rps3_motion *)rps3_alloc(cb, 1, sizeof *m);
    if (m == NULL) {
        goto oom;
    }
    m->path = dup_n(cb, name, strlen(name));
    m->text = dup_n(cb, text, p.len);
    m->wp = (double *)rps3_alloc(cb, n > 0 ? 4 * n : 1, sizeof(double));
    m->tr = (double *)rps3_alloc(cb, n > 1 ? 6 * (n - 1) : 1, sizeof(double));
    if (m->path == NULL || m->text == NULL || m->wp == NULL || m->tr == NULL) {
        goto oom;
    }
    m->n = n;
    m->profile = f.profile;
    m->has_dt = f.has_dt;
    m->dt = f.dt;
    memcpy(m->wp, f.waypoints, 4 * n * sizeof(double));
    pfree_all(&p);
    if (n < 2) {
        set_msg(msg, size, "%s: %lu [[waypoint]] table(s): a motion needs at least 2", name,
                (unsigned long)n);
        goto fail;
    }
    for (i = 0; i < n; i++) {
        static const char *const keys[4] = {"t", "z", "beta", "gamma"};
        const double *w = m->wp + 4 * i;
        int k;
        for (k = 0; k < 4; k++) {
            if (!isfinite(w[k])) {
                set_msg(msg, size, "%s: waypoint[%lu].%s = %s: expected a finite number", name,
                        (unsigned long)(i + 1), keys[k], num(a, w[k]));
                goto fail;
            }
        }
        if (i > 0 && !(w[0] > w[-4])) {
            set_msg(msg, size,
                    "%s: waypoint[%lu].t = %s: expected a time after waypoint[%lu].t = %s (waypoints "
                    "must be strictly increasing in t)",
                    name, (unsigned long)(i + 1), num(a, w[0]), (unsigned long)i, num(b, w[-4]));
            goto fail;
        }
    }
    if (f.has_dt && !(isfinite(f.dt) && f.dt > 0.0)) {
        set_msg(msg, size, "%s: dt = %s: expected a positive number of seconds", name, num(a, f.dt));
        goto fail;
    }
    if (f.profile == PROFILE_TRAPEZOID) {
        int k;
        if (!f.has_acc) {
            set_msg(msg, size,
                    "%s: profile = \"trapezoid\" needs max_acceleration = [z, beta, gamma] (m/s^2, "
                    "rad/s^2)",
                    name);
            goto fail;
        }
        for (k = 0; k < 3; k++) {
            if (!(isfinite(f.acc[k]) && f.acc[k] > 0.0)) {
                set_msg(msg, size, "%s: max_acceleration (%s) = %s: expected an acceleration > 0",
                        name, COORDS[k], num(a, f.acc[k]));
                goto fail;
            }
        }
        if (!trapezoid_segments(m, f.acc, name, msg, size)) {
            goto fail;
        }
    } else if (f.has_acc) {
        set_msg(msg, size, "%s: max_acceleration is only used by profile = \"trapezoid\"", name);
        goto fail;
    }
    return m;
oom:
    set_msg(msg, size, "%s: out of memory", name);
fail:
    pfree_all(&p);
    rps3_motion_free(cb, m);
    return NULL;
}

const char *rps3_motion_path(const rps3_motion *m)
{
    return m->path;
}

const char *rps3_motion_text(const rps3_motion *m)
{
    return m->text;
}

/* ---- Motion::state -------------------------------------------------------------------- */

static double clamp(double v, double lo, double hi)
{
    /* f64::clamp: NaN stays NaN. */
    if (v < lo) {
        return lo;
    }
    if (v > hi) {
        return hi;
    }
    return v;
}

void rps3_motion_state(const rps3_motion *m, double t, double s[9])
{
    size_t last = m->n - 1, seg, k;
    const double *w0, *w1;
    double big_t;
    for (k = 0; k < 9; k++) {
        s[k] = 0.0;
    }
    for (seg = 0; seg < m->n; seg++) {
        if (m->wp[4 * seg] > t) {
            break;
        }
    }
    if (seg == m->n || seg == 0) {
        const double *w = m->wp + 4 * (seg == 0 ? 0 : last);
        s[0] = w[1];
        s[1] = w[2];
        s[2] = w[3];
        return;
    }
    seg--;
    w0 = m->wp + 4 * seg;
    w1 = m->wp + 4 * (seg + 1);
    big_t = w1[0] - w0[0];
    for (k = 0; k < 3; k++) {
        double q0 = w0[1 + k], q1 = w1[1 + k], d = q1 - q0, q, qd, qdd;
        if (m->profile == PROFILE_TRAPEZOID) {
            double a = m->tr[6 * seg + 2 * k], ta = m->tr[6 * seg + 2 * k + 1];
            double u = clamp(t - w0[0], 0.0, big_t);
            if (a == 0.0) {
                q = q0;
                qd = 0.0;
                qdd = 0.0;
            } else if (u < ta) {
                q = q0 + 0.5 * a * u * u;
                qd = a * u;
                qdd = a;
            } else if (u <= big_t - ta) {
                q = q0 + a * ta * (u - 0.5 * ta);
                qd = a * ta;
                qdd = 0.0;
            } else {
                double r = big_t - u;
                q = q1 - 0.5 * a * r * r;
                qd = a * r;
                qdd = -a;
            }
        } else {
            double tau = clamp((t - w0[0]) / big_t, 0.0, 1.0), pp, dp, ddp;
            if (m->profile == PROFILE_QUINTIC) {
                double t2 = tau * tau;
                pp = t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2);
                dp = 30.0 * t2 * (1.0 - 2.0 * tau + t2);
                ddp = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2);
            } else {
                pp = tau * tau * (3.0 - 2.0 * tau);
                dp = 6.0 * tau * (1.0 - tau);
                ddp = 6.0 - 12.0 * tau;
            }
            q = q0 + d * pp;
            qd = d * dp / big_t;
            qdd = d * ddp / (big_t * big_t);
        }
        s[k] = q;
        s[3 + k] = qd;
        s[6 + k] = qdd;
    }
}

/* ---- LoadedMotion::load --------------------------------------------------------------- */

static int is_absolute(const char *name)
{
#ifdef _WIN32
    if (((name[0] >= 'A' && name[0] <= 'Z') || (name[0] >= 'a' && name[0] <= 'z')) && name[1] == ':' &&
        (name[2] == '/' || name[2] == '\\')) {
        return 1;
    }
    return (name[0] == '\\' && name[1] == '\\') || (name[0] == '/' && name[1] == '/');
#else
    return name[0] == '/';
#endif
}

rps3_motion *rps3_motion_load(const fmi2CallbackFunctions *cb, const char *dir,
                              const char *name, const rps3_params *p, char *msg, size_t size)
{
    char q[1024], e[256], *path, *text, *inner;
    size_t len = 0, i;
    int err = 0;
    rps3_motion *m;
    if (msg != NULL && size > 0) {
        msg[0] = '\0';
    }
    if (name == NULL) {
        name = "";
    }
    rps3_fmt_debug_str(q, sizeof q, name);
    if (is_absolute(name)) {
        path = dup_n(cb, name, strlen(name));
    } else if (dir != NULL) {
        path = rps3_path_join(cb, dir, name);
    } else {
        set_msg(msg, size,
                "motion_file = %s: a relative name is looked up in the FMU's resources folder, and "
                "the importer gave no fmuResourceLocation; give an absolute path",
                q);
        return NULL;
    }
    if (path == NULL) {
        set_msg(msg, size, "motion_file = %s: out of memory", q);
        return NULL;
    }
    text = rps3_read_file(cb, path, &len, &err);
    if (text != NULL && (strlen(text) != len || !rps3_is_utf8(text, len))) {
        rps3_free(cb, text);
        text = NULL;
        set_msg(e, sizeof e, "stream did not contain valid UTF-8");
    } else if (text == NULL) {
        rps3_io_error(e, sizeof e, err);
    }
    if (text == NULL) {
        set_msg(msg, size, "motion_file = %s: %s: cannot read the motion file: %s", q, path, e);
        rps3_free(cb, path);
        return NULL;
    }
    inner = (char *)rps3_alloc(cb, size > 0 ? size : 1, 1);
    if (inner == NULL) {
        set_msg(msg, size, "motion_file = %s: out of memory", q);
        rps3_free(cb, text);
        rps3_free(cb, path);
        return NULL;
    }
    m = rps3_motion_parse(cb, path, text, inner, size > 0 ? size : 1);
    rps3_free(cb, text);
    rps3_free(cb, path);
    if (m == NULL) {
        set_msg(msg, size, "motion_file = %s: %s", q, inner);
        rps3_free(cb, inner);
        return NULL;
    }
    /* check_waypoints (fmu/src/model.rs). */
    for (i = 0; i < m->n; i++) {
        const double *w = m->wp + 4 * i;
        double leg_len[3], det_ja;
        char t[RPS3_F64_BUF];
        rps3_pose_kinematics(p->set.model, w + 1, leg_len, &det_ja);
        if (rps3_workspace_check(p, w + 1, leg_len, det_ja, inner, size > 0 ? size : 1) != RPS3_OK) {
            set_msg(msg, size, "motion_file = %s: %s: waypoint[%lu] (t = %s s) is outside the workspace: %s",
                    q, m->path, (unsigned long)(i + 1), num(t, w[0]), inner);
            rps3_free(cb, inner);
            rps3_motion_free(cb, m);
            return NULL;
        }
    }
    rps3_free(cb, inner);
    return m;
}
