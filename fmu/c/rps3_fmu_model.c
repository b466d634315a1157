/* What the two models of the rpsgen C FMU runtime share: the values by role, set and get,
 * the parameters with their validation cache, the checks after each kernel, the output
 * slots, setup and the end of initialization, the copy and release of the data, fmi2Reset,
 * the argument handling of fmi2GetDirectionalDerivative, and the dispatch by kind to the
 * model files rps3_fmu_inverse.c and rps3_fmu_forward.c (rps3_fmu_models.h). A port of
 * fmu/src/instance.rs, fmu/src/model.rs and fmu/src/derivatives.rs of the Rust runtime;
 * every kernel call is followed by the checks of rps3-generated's safe API
 * (generated/src/lib.rs) in the same order, with the messages of rps3_model::EvalError.
 * The messages print numbers as Rust does ({} and {:?} and {:e}), because the tests and
 * the users compare them with the Rust runtime's.
 *
 * Part of the rpsgen C FMU runtime (fmu/c/, see rps3_fmu.h). Strict C99, no globals, no
 * allocation other than through the importer's callbacks. */

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "rps3_fmu_models.h"

/* ---- constants of rps3-model -------------------------------------------------------------- */

/* rps3_model::DET_JA_MIN (model/src/output.rs). */
static const double DET_JA_MIN = 1e-6;
/* The home pose inside the flat limits (rps3_model::LIMIT_NAMES: limits.home[1..3]). */
enum { LIMIT_HOME = 8 };
/* rps3_model::STATE_NAMES. */
const char *const rps3_state_names[RPS3_N_STATE] = {"z",      "beta",  "gamma",  "zd",     "betad",
                                                    "gammad", "zdd",   "betadd", "gammadd"};

/* The functions of the instance's model. */
static const rps3_model_ops *ops_of(const rps3_instance *inst)
{
    return inst->kind == RPS3_KIND_FORWARD ? &rps3_forward_model : &rps3_inverse_model;
}

/* ---- messages: a bounded string builder and Rust's float formatting -------------------------- */

void rps3_sb_init(rps3_sbuf *b, char *buf, size_t size)
{
    b->buf = buf;
    b->size = size;
    b->len = 0;
    if (size > 0) {
        buf[0] = '\0';
    }
}

void rps3_sb_puts(rps3_sbuf *b, const char *s)
{
    if (b->size == 0) {
        return;
    }
    while (*s != '\0' && b->len + 1 < b->size) {
        b->buf[b->len++] = *s++;
    }
    b->buf[b->len] = '\0';
}

void rps3_sb_printf(rps3_sbuf *b, const char *fmt, ...)
{
    va_list ap;
    int n;
    if (b->size == 0 || b->len + 1 >= b->size) {
        return;
    }
    va_start(ap, fmt);
    n = vsnprintf(b->buf + b->len, b->size - b->len, fmt, ap);
    va_end(ap);
    if (n < 0) {
        b->buf[b->len] = '\0';
        return;
    }
    b->len += (size_t)n;
    if (b->len >= b->size) {
        b->len = b->size - 1;
    }
}

/* Rust's `{}`, `{:e}` and `{:?}` of an f64 (rps3_fmt_f64). */
void rps3_sb_display(rps3_sbuf *b, double x)
{
    char buf[RPS3_F64_BUF];
    rps3_sb_puts(b, rps3_fmt_f64(buf, x, RPS3_FMT_DISPLAY));
}

void rps3_sb_exp(rps3_sbuf *b, double x)
{
    char buf[RPS3_F64_BUF];
    rps3_sb_puts(b, rps3_fmt_f64(buf, x, RPS3_FMT_EXP));
}

void rps3_sb_debug(rps3_sbuf *b, double x)
{
    char buf[RPS3_F64_BUF];
    rps3_sb_puts(b, rps3_fmt_f64(buf, x, RPS3_FMT_DEBUG));
}

/* Rust's `{:?}` of an [f64; n]: "[0.3, 0.0, 1e-7]". */
void rps3_sb_debug_array(rps3_sbuf *b, const double *x, size_t n)
{
    size_t i;
    rps3_sb_puts(b, "[");
    for (i = 0; i < n; i++) {
        if (i > 0) {
            rps3_sb_puts(b, ", ");
        }
        rps3_sb_debug(b, x[i]);
    }
    rps3_sb_puts(b, "]");
}

/* ---- the table of an instance ----------------------------------------------------------- */

static int present(const rps3_instance *inst, const rps3_var *v)
{
    switch (v->presence) {
    case RPS3_WITH_HYDRAULICS:
        return inst->resource_params.has_hydraulics;
    case RPS3_WITH_SUPPLY:
        return inst->resource_params.has_hydraulics && inst->resource_params.has_supply;
    default:
        return 1;
    }
}

const rps3_var *rps3_var_of(const rps3_instance *inst, fmi2ValueReference vr)
{
    if (vr >= RPS3_VR_LIMIT || inst->var_of_vr[vr] == 0) {
        return NULL;
    }
    return &inst->vars[inst->var_of_vr[vr] - 1];
}

/* The present variable of a role and index (the first one in table order), or NULL: from
 * the instance's index, filled at instantiation. */
static const rps3_var *var_of_role(const rps3_instance *inst, int role, int index)
{
    unsigned short k;
    if (role < 0 || role >= RPS3_N_ROLES || index < 0 || index >= RPS3_ROLE_INDEX_LIMIT) {
        return NULL;
    }
    k = inst->var_of_role[role][index];
    return k != 0 ? &inst->vars[k - 1] : NULL;
}

/* The value of a role (Instance::value); 0 when this kind has no such variable. */
double rps3_role_value(const rps3_instance *inst, int role, int index)
{
    const rps3_var *v = var_of_role(inst, role, index);
    return v != NULL ? inst->data.values[v->vr] : 0.0;
}

const char *rps3_role_name(const rps3_instance *inst, int role, int index)
{
    const rps3_var *v = var_of_role(inst, role, index);
    return v != NULL ? v->name : "?";
}

const char *rps3_model_id(const rps3_instance *inst)
{
    return rps3_model_identifiers[inst->kind == RPS3_KIND_FORWARD ? 1 : 0];
}

static const char *type_name(int type)
{
    switch (type) {
    case RPS3_REAL:
        return "Real";
    case RPS3_INTEGER:
        return "Integer";
    default:
        return "String";
    }
}

static unsigned int max_vr(const rps3_instance *inst)
{
    unsigned int vr, m = 0;
    for (vr = 0; vr < RPS3_VR_LIMIT; vr++) {
        if (inst->var_of_vr[vr] != 0) {
            m = vr;
        }
    }
    return m;
}

/* Instance::variable. */
static const rps3_var *variable(const rps3_instance *inst, fmi2ValueReference vr, char *msg,
                                size_t size)
{
    const rps3_var *v = rps3_var_of(inst, vr);
    if (v == NULL) {
        rps3_sbuf b;
        rps3_sb_init(&b, msg, size);
        rps3_sb_printf(&b, "unknown value reference %u: %s has value references 0 to %u", vr,
                       rps3_model_id(inst), max_vr(inst));
    }
    return v;
}

/* Instance::typed. */
const rps3_var *rps3_typed(const rps3_instance *inst, fmi2ValueReference vr, int type,
                           const char *func, char *msg, size_t size)
{
    const rps3_var *v = variable(inst, vr, msg, size);
    if (v != NULL && v->type != type) {
        rps3_sbuf b;
        rps3_sb_init(&b, msg, size);
        rps3_sb_printf(&b, "%s: value reference %u (%s) is a %s variable, not %s", func, vr,
                       v->name, type_name(v->type), type_name(type));
        return NULL;
    }
    return v;
}

/* The index of a flat parameter by its name (rps3_model::PARAM_NAMES). */
static int param_index(const char *name)
{
    int i;
    for (i = 0; i < RPS3_N_PARAMS; i++) {
        if (strcmp(rps3_param_names[i], name) == 0) {
            return i;
        }
    }
    return -1;
}

/* The flat indices of gravity[1..3], platform.external_force[1..3] and
 * platform.external_torque[1..3]. */
typedef struct {
    int gravity[3];
    int load[6];
} load_indices;

static void get_load_indices(load_indices *ix)
{
    int k;
    for (k = 0; k < 3; k++) {
        char name[64];
        snprintf(name, sizeof name, "gravity[%d]", k + 1);
        ix->gravity[k] = param_index(name);
        snprintf(name, sizeof name, "platform.external_force[%d]", k + 1);
        ix->load[k] = param_index(name);
        snprintf(name, sizeof name, "platform.external_torque[%d]", k + 1);
        ix->load[3 + k] = param_index(name);
    }
}

/* ---- the checks of rps3-generated's safe API (EvalError's messages) -------------------------- */

/* check_finite: "non-finite input: {name} = {value}". */
int rps3_check_finite(const double *x, const char *const *names, size_t n, char *err,
                      size_t size)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (!isfinite(x[i])) {
            rps3_sbuf b;
            rps3_sb_init(&b, err, size);
            rps3_sb_printf(&b, "non-finite input: %s = ", names[i]);
            rps3_sb_display(&b, x[i]);
            return 1;
        }
    }
    return 0;
}

/* check_output: "the result is not finite ({name} = {value}); the state is out of range";
 * `names` NULL: every value is called `name`. */
int rps3_check_output(const double *x, const char *const *names, const char *name, size_t n,
                      char *err, size_t size)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (!isfinite(x[i])) {
            rps3_sbuf b;
            rps3_sb_init(&b, err, size);
            rps3_sb_printf(&b, "the result is not finite (%s = ", names != NULL ? names[i] : name);
            rps3_sb_display(&b, x[i]);
            rps3_sb_puts(&b, "); the state is out of range");
            return 1;
        }
    }
    return 0;
}

/* check_pose: the workspace, then positive leg lengths, then |det JA| >= DET_JA_MIN. */
int rps3_check_pose(const rps3_params *p, const double q[3], double det_ja,
                    const double leg_len[3], char *err, size_t size)
{
    int i;
    rps3_sbuf b;
    if (rps3_workspace_check(p, q, leg_len, det_ja, err, size) != RPS3_OK) {
        return 1;
    }
    for (i = 0; i < 3; i++) {
        if (!(leg_len[i] > 0.0)) {
            rps3_sb_init(&b, err, size);
            rps3_sb_printf(&b, "leg %d has non-positive length ", i + 1);
            rps3_sb_display(&b, leg_len[i]);
            rps3_sb_puts(&b, " m");
            return 1;
        }
    }
    if (!(fabs(det_ja) >= DET_JA_MIN)) {
        rps3_sb_init(&b, err, size);
        rps3_sb_puts(&b, "singular pose: |det JA| = ");
        rps3_sb_exp(&b, det_ja);
        rps3_sb_puts(&b, " m^2 is below the threshold ");
        rps3_sb_exp(&b, DET_JA_MIN);
        return 1;
    }
    return 0;
}

int rps3_check_det_m(double det_m, char *err, size_t size)
{
    if (!(fabs(det_m) > 0.0)) {
        rps3_sbuf b;
        rps3_sb_init(&b, err, size);
        rps3_sb_puts(&b, "singular mass matrix: det M = ");
        rps3_sb_exp(&b, det_m);
        return 1;
    }
    return 0;
}

/* check_inverse: finite state, the pose, finite output (rps3_generated::check_inverse). */
int rps3_check_inverse(const rps3_params *p, const double s[RPS3_N_STATE],
                       const double out[RPS3_N_INVERSE_OUT], char *err, size_t size)
{
    if (rps3_check_finite(s, rps3_state_names, RPS3_N_STATE, err, size)) {
        return 1;
    }
    if (rps3_check_pose(p, s, out[RPS3_OUT_DET_JA], out + RPS3_OUT_LEG_LEN, err, size)) {
        return 1;
    }
    /* INVERSE_OUT_NAMES are the names of the first output slots. */
    return rps3_check_output(out, rps3_slot_names, NULL, RPS3_N_INVERSE_OUT, err, size);
}

/* rps3_generated::inverse_dynamics. */
int rps3_eval_inverse(const rps3_params *p, const double s[RPS3_N_STATE],
                      double out[RPS3_N_INVERSE_OUT], char *err, size_t size)
{
    rps3_kernel_inverse_prepared(p->set.model, p->pre_inverse, s, out);
    return rps3_check_inverse(p, s, out, err, size);
}

/* ---- parameters -------------------------------------------------------------------------- */

/* Instance::params: the values as currently set, validated. */
static rps3_result current_params(rps3_instance *inst, rps3_params *out, char *msg,
                                  size_t size)
{
    rps3_param_set set;
    int has[RPS3_N_HYDRAULIC_PARAMS] = {0};
    size_t i;
    memset(&set, 0, sizeof set);
    for (i = 0; i < inst->n_vars; i++) {
        const rps3_var *v = &inst->vars[i];
        double x;
        if (!present(inst, v)) {
            continue;
        }
        x = inst->data.values[v->vr];
        switch (v->role) {
        case RPS3_ROLE_MODEL:
            set.model[v->index] = x;
            break;
        case RPS3_ROLE_LIMIT:
            set.limits[v->index] = x;
            break;
        case RPS3_ROLE_HYDRAULIC:
            set.hydraulics[v->index] = x;
            has[v->index] = 1;
            break;
        default:
            break;
        }
    }
    if (has[0] && has[1] && has[2]) {
        set.has_hydraulics = 1;
        set.has_supply = has[3];
    } else {
        memset(set.hydraulics, 0, sizeof set.hydraulics);
    }
    if (inst->validated_ok && memcmp(&set, &inst->validated_set, sizeof set) == 0) {
        *out = inst->validated;
        return RPS3_OK;
    }
    if (rps3_fmu_params_validate(&set, out, msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    inst->validated_set = set;
    inst->validated = *out;
    inst->validated_ok = 1;
    return RPS3_OK;
}

/* Instance::check_own_parameters. */
static rps3_result check_own_parameters(const rps3_instance *inst, char *msg, size_t size)
{
    rps3_sbuf b;
    size_t i;
    int problems = 0;
    rps3_sb_init(&b, msg, size);
    for (i = 0; i < inst->n_vars; i++) {
        const rps3_var *v = &inst->vars[i];
        double x;
        if (!present(inst, v)) {
            continue;
        }
        x = inst->data.values[v->vr];
        if (v->role == RPS3_ROLE_INTEGRATOR_STEP && !(x > 0.0 && isfinite(x))) {
            rps3_sb_puts(&b, problems++ ? "; " : "invalid parameters: ");
            rps3_sb_puts(&b, "integrator_step = ");
            rps3_sb_display(&b, x);
            rps3_sb_puts(&b, ": expected a finite step > 0 s");
        } else if (v->role == RPS3_ROLE_TRAJECTORY && x != 0.0 && x != 1.0) {
            rps3_sb_puts(&b, problems++ ? "; " : "invalid parameters: ");
            rps3_sb_puts(&b, "trajectory = ");
            rps3_sb_display(&b, x);
            rps3_sb_puts(&b, ": expected 0 or 1");
        }
    }
    return problems ? RPS3_ERROR : RPS3_OK;
}

/* Both: the validated parameters and the instance's own checks (Instance::outputs). */
rps3_result rps3_checked_params(rps3_instance *inst, rps3_params *p, char *msg,
                                size_t size)
{
    if (current_params(inst, p, msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    return check_own_parameters(inst, msg, size);
}

void rps3_wrench(const rps3_instance *inst, double u[6])
{
    int k;
    for (k = 0; k < 6; k++) {
        u[k] = rps3_role_value(inst, RPS3_ROLE_WRENCH, k);
    }
}

/* Instance::loaded: the parameters with the external-wrench inputs added to the platform's
 * external force and torque; nonzero (a refusal, the reason in err) when a sum is not
 * finite. */
int rps3_loaded(const rps3_instance *inst, const rps3_params *p, rps3_params *out, char *err,
                size_t size)
{
    double u[6];
    load_indices ix;
    rps3_param_set set;
    int k;
    rps3_wrench(inst, u);
    *out = *p;
    if (u[0] == 0.0 && u[1] == 0.0 && u[2] == 0.0 && u[3] == 0.0 && u[4] == 0.0 &&
        u[5] == 0.0) {
        return 0;
    }
    get_load_indices(&ix);
    set = p->set;
    for (k = 0; k < 6; k++) {
        set.model[ix.load[k]] += u[k];
    }
    for (k = 0; k < 6; k++) {
        double sum = set.model[ix.load[k]];
        if (!isfinite(sum)) {
            rps3_sbuf b;
            rps3_sb_init(&b, err, size);
            rps3_sb_printf(&b, "the input %s = ", rps3_role_name(inst, RPS3_ROLE_WRENCH, k));
            rps3_sb_debug(&b, u[k]);
            rps3_sb_printf(&b, " added to platform.%s[%d] = ",
                           k < 3 ? "external_force" : "external_torque", k % 3 + 1);
            rps3_sb_debug(&b, p->set.model[ix.load[k]]);
            rps3_sb_puts(&b, " gives ");
            rps3_sb_debug(&b, sum);
            rps3_sb_puts(&b, ": expected a finite load");
            return 1;
        }
    }
    /* The loads enter validation only through "every value finite" (checked above), and
     * nothing derived at validation (det JA at home) depends on them: `p` with these sums
     * is valid as it is, without validating it again on every evaluation. The prepared
     * arrays are derived from the model parameters: prepared again. */
    out->set = set;
    rps3_prepare_kernels(out);
    return 0;
}


/* ---- states and outputs ------------------------------------------------------------------ */

/* instance.rs `slots`: DesignOutput::to_array then State::to_array, the slots no variable
 * shows 0; a refusal when a shown one is not finite. */
int rps3_make_slots(const rps3_instance *inst, const double s[RPS3_N_STATE],
                    const double design[RPS3_N_DESIGN_OUT], double t,
                    double out[RPS3_N_OUTPUT_SLOTS], char *err, size_t size)
{
    int i;
    for (i = 0; i < RPS3_N_OUTPUT_SLOTS; i++) {
        double v = i < RPS3_N_DESIGN_OUT ? design[i] : s[i - RPS3_N_DESIGN_OUT];
        out[i] = inst->shown[i] ? v : 0.0;
    }
    for (i = 0; i < RPS3_N_OUTPUT_SLOTS; i++) {
        if (!isfinite(out[i])) {
            const rps3_var *v = var_of_role(inst, RPS3_ROLE_OUTPUT, i);
            rps3_sbuf b;
            rps3_sb_init(&b, err, size);
            rps3_sb_puts(&b, "at t = ");
            rps3_sb_display(&b, t);
            rps3_sb_printf(&b, " s %s = ", v != NULL ? v->name : "an output");
            rps3_sb_display(&b, out[i]);
            rps3_sb_puts(&b, " is not finite; the state is out of range");
            return 1;
        }
    }
    return 0;
}

/* instance.rs `home_outputs`: the outputs at the home pose at rest (zeros if that fails). */
static void home_outputs(const rps3_instance *inst, const rps3_params *p,
                         double out[RPS3_N_OUTPUT_SLOTS])
{
    double s[RPS3_N_STATE] = {0}, design[RPS3_N_DESIGN_OUT];
    char err[RPS3_MSG_MAX];
    int i;
    for (i = 0; i < 3; i++) {
        s[i] = p->set.limits[LIMIT_HOME + i];
    }
    if (ops_of(inst)->home_design(p, s, design, err, sizeof err) ||
        rps3_make_slots(inst, s, design, 0.0, out, err, sizeof err)) {
        for (i = 0; i < RPS3_N_OUTPUT_SLOTS; i++) {
            out[i] = 0.0;
        }
    }
}

/* Instance::outputs_at: the outputs at time t with the current state and inputs; nonzero
 * (the reason in err) when that state is refused. */
int rps3_outputs_at(const rps3_instance *inst, const rps3_params *p, double t,
                    double out[RPS3_N_OUTPUT_SLOTS], char *err, size_t size)
{
    rps3_params ld;
    char why[RPS3_MSG_MAX];
    rps3_sbuf b;
    if (rps3_loaded(inst, p, &ld, why, sizeof why)) {
        rps3_sb_init(&b, err, size);
        rps3_sb_puts(&b, "at t = ");
        rps3_sb_display(&b, t);
        rps3_sb_puts(&b, " s ");
        rps3_sb_puts(&b, why);
        return 1;
    }
    return ops_of(inst)->outputs_at(inst, p, &ld, t, out, err, size);
}

/* ---- life of the data -------------------------------------------------------------------- */

rps3_result rps3_data_copy(const fmi2CallbackFunctions *cb, rps3_data *dst,
                           const rps3_data *src, char *msg, size_t size)
{
    *dst = *src;
    dst->motion_file = NULL;
    dst->motion = NULL;
    if (src->motion_file != NULL) {
        dst->motion_file = rps3_strdup(cb, src->motion_file);
        if (dst->motion_file == NULL) {
            rps3_msg(msg, size, "out of memory (a copy of motion_file)");
            return RPS3_ERROR;
        }
    }
    if (src->motion != NULL) {
        dst->motion = rps3_motion_parse(cb, rps3_motion_path(src->motion),
                                        rps3_motion_text(src->motion), msg, size);
        if (dst->motion == NULL) {
            rps3_free(cb, dst->motion_file);
            dst->motion_file = NULL;
            return RPS3_ERROR;
        }
    }
    return RPS3_OK;
}

void rps3_data_release(const fmi2CallbackFunctions *cb, rps3_data *d)
{
    if (d->motion_file != NULL) {
        rps3_free(cb, d->motion_file);
        d->motion_file = NULL;
    }
    if (d->motion != NULL) {
        rps3_motion_free(cb, d->motion);
        d->motion = NULL;
    }
}

rps3_result rps3_model_instantiate(rps3_instance *inst, char *msg, size_t size)
{
    rps3_params p;
    size_t i;
    double home[RPS3_N_STATE] = {0}, hold[3] = {NAN, NAN, NAN};
    if (rps3_fmu_params_validate(&inst->resource_params, &p, msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    memset(inst->var_of_vr, 0, sizeof inst->var_of_vr);
    memset(inst->var_of_role, 0, sizeof inst->var_of_role);
    memset(inst->shown, 0, sizeof inst->shown);
    memset(&inst->data, 0, sizeof inst->data);
    for (i = 0; i < RPS3_VR_LIMIT; i++) {
        inst->data.values[i] = NAN;
    }
    for (i = 0; i < 3; i++) {
        home[i] = p.set.limits[LIMIT_HOME + i];
    }
    ops_of(inst)->holding_forces(&p, home, hold);
    for (i = 0; i < inst->n_vars; i++) {
        const rps3_var *v = &inst->vars[i];
        double x = NAN;
        if (!present(inst, v) || v->vr >= RPS3_VR_LIMIT) {
            continue;
        }
        inst->var_of_vr[v->vr] = (unsigned short)(i + 1);
        if (v->role < RPS3_N_ROLES && v->index < RPS3_ROLE_INDEX_LIMIT &&
            inst->var_of_role[v->role][v->index] == 0) {
            inst->var_of_role[v->role][v->index] = (unsigned short)(i + 1);
        }
        if (v->role == RPS3_ROLE_OUTPUT && v->index < RPS3_N_OUTPUT_SLOTS) {
            inst->shown[v->index] = 1;
        }
        switch (v->start_kind) {
        case RPS3_START_CONST:
            x = v->start;
            break;
        case RPS3_START_PARAM:
            if (v->role == RPS3_ROLE_MODEL) {
                x = p.set.model[v->index];
            } else if (v->role == RPS3_ROLE_LIMIT) {
                x = p.set.limits[v->index];
            } else if (v->role == RPS3_ROLE_HYDRAULIC) {
                x = p.set.hydraulics[v->index];
            }
            break;
        case RPS3_START_HOME:
            x = v->index < 3 ? home[v->index] : 0.0;
            break;
        case RPS3_START_HOLD:
            x = v->index < 3 ? hold[v->index] : NAN;
            break;
        default:
            break;
        }
        inst->data.values[v->vr] = x;
    }
    inst->mode = RPS3_MODE_INSTANTIATED;
    home_outputs(inst, &p, inst->data.last_outputs);
    ops_of(inst)->start_state(inst, inst->data.x);
    inst->initial = inst->data;
    return RPS3_OK;
}

rps3_result rps3_model_reset(rps3_instance *inst, char *msg, size_t size)
{
    rps3_data copy;
    if (rps3_data_copy(&inst->cb, &copy, &inst->initial, msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    rps3_data_release(&inst->cb, &inst->data);
    inst->data = copy;
    inst->mode = RPS3_MODE_INSTANTIATED;
    return RPS3_OK;
}

/* ---- values ------------------------------------------------------------------------------ */

static int fixed_parameter_mode(const rps3_instance *inst)
{
    return inst->mode == RPS3_MODE_INSTANTIATED || inst->mode == RPS3_MODE_INITIALIZATION;
}

static void fixed_parameter_message(const rps3_instance *inst, const rps3_var *v,
                                    fmi2ValueReference vr, const char *func, char *msg,
                                    size_t size)
{
    rps3_sbuf b;
    rps3_sb_init(&b, msg, size);
    rps3_sb_printf(&b,
                   "%s: %s (value reference %u) is a fixed parameter; it can only be set before "
                   "fmi2ExitInitializationMode (state is %s)",
                   func, v->name, vr, rps3_mode_names[inst->mode]);
}

/* variables.rs limit_value_admissible: the coordinate ranges may be infinite. */
static int limit_value_admissible(int i, double x)
{
    if (i >= 2 && i <= 7) {
        return !isnan(x);
    }
    return isfinite(x);
}

/* Instance::check_set. */
static const rps3_var *check_set(const rps3_instance *inst, fmi2ValueReference vr, double value,
                                 int type, const char *func, char *msg, size_t size)
{
    const rps3_var *v = rps3_typed(inst, vr, type, func, msg, size);
    rps3_sbuf b;
    if (v == NULL) {
        return NULL;
    }
    if (v->causality == RPS3_OUTPUT || v->causality == RPS3_LOCAL) {
        rps3_sb_init(&b, msg, size);
        rps3_sb_printf(&b, "%s: %s (value reference %u) is an output; outputs cannot be set", func,
                       v->name, vr);
        return NULL;
    }
    if (v->causality == RPS3_PARAMETER && !fixed_parameter_mode(inst)) {
        fixed_parameter_message(inst, v, vr, func, msg, size);
        return NULL;
    }
    if (v->role == RPS3_ROLE_LIMIT) {
        if (!limit_value_admissible(v->index, value)) {
            rps3_sb_init(&b, msg, size);
            rps3_sb_printf(&b, "%s: %s = ", func, v->name);
            rps3_sb_display(&b, value);
            rps3_sb_printf(&b, ": expected %s",
                           isnan(value) ? "a number (-INF or INF for no bound)"
                                        : "a finite number");
            return NULL;
        }
    } else if (!isfinite(value)) {
        rps3_sb_init(&b, msg, size);
        rps3_sb_printf(&b, "%s: %s = ", func, v->name);
        rps3_sb_display(&b, value);
        rps3_sb_puts(&b, ": expected a finite number");
        return NULL;
    }
    if (v->role == RPS3_ROLE_TRAJECTORY && value != 0.0 && value != 1.0) {
        rps3_sb_init(&b, msg, size);
        rps3_sb_printf(&b, "%s: trajectory = ", func);
        rps3_sb_display(&b, value);
        rps3_sb_puts(&b, ": expected 0 (motion from the inputs) or 1 (built-in paper trajectory)");
        return NULL;
    }
    return v;
}

rps3_result rps3_set_values(rps3_instance *inst, const fmi2ValueReference *vr, size_t n,
                            const double *values, int type, const char *func, char *msg,
                            size_t size)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (check_set(inst, vr[i], values[i], type, func, msg, size) == NULL) {
            return RPS3_ERROR;
        }
    }
    for (i = 0; i < n; i++) {
        inst->data.values[vr[i]] = values[i];
    }
    return RPS3_OK;
}

rps3_result rps3_get_values(rps3_instance *inst, const fmi2ValueReference *vr, size_t n,
                            double *values, int type, const char *func, char *msg, size_t size)
{
    size_t i;
    int any_output = 0;
    rps3_result verdict = RPS3_OK;
    double now[RPS3_N_OUTPUT_SLOTS];
    const double *outputs = inst->data.last_outputs;
    for (i = 0; i < n; i++) {
        const rps3_var *v = rps3_typed(inst, vr[i], type, func, msg, size);
        if (v == NULL) {
            return RPS3_ERROR;
        }
        any_output |= v->role == RPS3_ROLE_OUTPUT;
    }
    if (any_output) {
        rps3_params p;
        char why[RPS3_MSG_MAX];
        if (rps3_checked_params(inst, &p, msg, size) != RPS3_OK) {
            return RPS3_ERROR;
        }
        if (rps3_outputs_at(inst, &p, inst->data.time, now, why, sizeof why) == 0) {
            memcpy(inst->data.last_outputs, now, sizeof now);
        } else {
            rps3_sbuf b;
            rps3_sb_init(&b, msg, size);
            rps3_sb_printf(&b, "%s: %s; the outputs keep their last valid values", func, why);
            verdict = RPS3_DISCARD;
        }
    }
    for (i = 0; i < n; i++) {
        const rps3_var *v = rps3_var_of(inst, vr[i]);
        values[i] = v->role == RPS3_ROLE_OUTPUT ? outputs[v->index] : inst->data.values[vr[i]];
    }
    return verdict;
}

rps3_result rps3_set_strings(rps3_instance *inst, const fmi2ValueReference *vr, size_t n,
                             const fmi2String *values, const char *func, char *msg,
                             size_t size)
{
    size_t i;
    for (i = 0; i < n; i++) {
        const rps3_var *v = rps3_typed(inst, vr[i], RPS3_STRING, func, msg, size);
        if (v == NULL) {
            return RPS3_ERROR;
        }
        if (!fixed_parameter_mode(inst)) {
            fixed_parameter_message(inst, v, vr[i], func, msg, size);
            return RPS3_ERROR;
        }
    }
    /* motion_file is the only String variable: the last value wins. */
    for (i = 0; i < n; i++) {
        char *copy = NULL;
        if (values[i] != NULL && values[i][0] != '\0') {
            copy = rps3_strdup(&inst->cb, values[i]);
            if (copy == NULL) {
                rps3_msg(msg, size, "%s: out of memory (a copy of the value)", func);
                return RPS3_ERROR;
            }
        }
        if (inst->data.motion_file != NULL) {
            rps3_free(&inst->cb, inst->data.motion_file);
        }
        inst->data.motion_file = copy;
    }
    return RPS3_OK;
}

rps3_result rps3_get_strings(rps3_instance *inst, const fmi2ValueReference *vr, size_t n,
                             fmi2String *values, const char *func, char *msg, size_t size)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (rps3_typed(inst, vr[i], RPS3_STRING, func, msg, size) == NULL) {
            return RPS3_ERROR;
        }
    }
    for (i = 0; i < n; i++) {
        values[i] = inst->data.motion_file != NULL ? inst->data.motion_file : "";
    }
    return RPS3_OK;
}

/* ---- experiment, initialization, steps --------------------------------------------------- */

rps3_result rps3_setup_experiment(rps3_instance *inst, double start, int stop_defined,
                                  double stop, char *msg, size_t size)
{
    rps3_sbuf b;
    if (!isfinite(start)) {
        rps3_sb_init(&b, msg, size);
        rps3_sb_puts(&b, "fmi2SetupExperiment: startTime = ");
        rps3_sb_display(&b, start);
        rps3_sb_puts(&b, ": expected a finite time");
        return RPS3_ERROR;
    }
    if (stop_defined && (isnan(stop) || stop < start)) {
        rps3_sb_init(&b, msg, size);
        rps3_sb_puts(&b, "fmi2SetupExperiment: stopTime = ");
        rps3_sb_display(&b, stop);
        rps3_sb_puts(&b, ": expected a time >= startTime = ");
        rps3_sb_display(&b, start);
        return RPS3_ERROR;
    }
    inst->data.start_time = start;
    inst->data.time = start;
    inst->data.stop_defined = stop_defined ? 1 : 0;
    inst->data.stop_time = stop_defined ? stop : 0.0;
    return RPS3_OK;
}

rps3_result rps3_exit_initialization(rps3_instance *inst, char *msg, size_t size)
{
    rps3_params p;
    char a[RPS3_MSG_MAX], own[RPS3_MSG_MAX], why[RPS3_MSG_MAX];
    rps3_result pr = current_params(inst, &p, a, sizeof a);
    rps3_result orr = check_own_parameters(inst, own, sizeof own);
    const rps3_model_ops *ops = ops_of(inst);
    double x[RPS3_N_X], out[RPS3_N_OUTPUT_SLOTS];
    int from_inputs;
    rps3_sbuf b;
    if (pr != RPS3_OK || orr != RPS3_OK) {
        rps3_sb_init(&b, msg, size);
        if (pr != RPS3_OK && orr != RPS3_OK) {
            rps3_sb_printf(&b, "%s; %s", a, own);
        } else {
            rps3_sb_puts(&b, pr != RPS3_OK ? a : own);
        }
        return RPS3_ERROR;
    }
    if (inst->data.motion != NULL) {
        rps3_motion_free(&inst->cb, inst->data.motion);
        inst->data.motion = NULL;
    }
    ops->start_state(inst, x);
    if (ops->exit_initialization(inst, &p, x, msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    from_inputs = ops->motion_from_inputs(inst);
    memcpy(inst->data.x, x, sizeof x);
    inst->mode = inst->interface == RPS3_ME ? RPS3_MODE_EVENT : RPS3_MODE_STEP_COMPLETE;
    if (rps3_outputs_at(inst, &p, inst->data.time, out, why, sizeof why) == 0) {
        memcpy(inst->data.last_outputs, out, sizeof out);
    } else if (from_inputs) {
        home_outputs(inst, &p, inst->data.last_outputs);
    } else {
        rps3_sb_init(&b, msg, size);
        rps3_sb_printf(&b, "the run cannot start: %s", why);
        return RPS3_ERROR;
    }
    return RPS3_OK;
}

rps3_result rps3_set_input_derivatives(rps3_instance *inst, const fmi2ValueReference *vr,
                                       size_t n, const fmi2Integer *order,
                                       const double *values, char *msg, size_t size)
{
    return ops_of(inst)->set_input_derivatives(inst, vr, n, order, values, msg, size);
}

/* The message of a discarded fmi2DoStep. */
void rps3_step_discarded(char *msg, size_t size, double tc, double h, double t, const char *why)
{
    rps3_sbuf b;
    rps3_sb_init(&b, msg, size);
    rps3_sb_puts(&b, "fmi2DoStep: the step from ");
    rps3_sb_display(&b, tc);
    rps3_sb_puts(&b, " s by ");
    rps3_sb_display(&b, h);
    rps3_sb_printf(&b, " s is discarded: %s; the FMU stays at t = ", why);
    rps3_sb_display(&b, t);
    rps3_sb_puts(&b, " s (fmi2LastSuccessfulTime) with its state unchanged; restore an FMU state "
                "saved with fmi2GetFMUstate (fmi2SetFMUstate) to go on");
}

rps3_result rps3_do_step(rps3_instance *inst, double tc, double h, char *msg, size_t size)
{
    double t = inst->data.time;
    double tol = 1e-9 * (1.0 + fabs(t));
    double out[RPS3_N_OUTPUT_SLOTS];
    char why[RPS3_MSG_MAX];
    rps3_params p;
    rps3_result r;
    rps3_sbuf b;
    if (!isfinite(tc) || fabs(tc - t) > tol) {
        rps3_sb_init(&b, msg, size);
        rps3_sb_puts(&b, "fmi2DoStep: currentCommunicationPoint = ");
        rps3_sb_display(&b, tc);
        rps3_sb_puts(&b, " s does not match the FMU's time ");
        rps3_sb_display(&b, t);
        rps3_sb_puts(&b, " s (tolerance ");
        rps3_sb_exp(&b, tol);
        rps3_sb_puts(&b, " s)");
        return RPS3_ERROR;
    }
    if (!(h > 0.0 && isfinite(h))) {
        rps3_sb_init(&b, msg, size);
        rps3_sb_puts(&b, "fmi2DoStep: communicationStepSize = ");
        rps3_sb_display(&b, h);
        rps3_sb_puts(&b, " s: expected a finite step > 0");
        return RPS3_ERROR;
    }
    if (!isfinite(tc + h)) {
        rps3_sb_init(&b, msg, size);
        rps3_sb_puts(&b, "fmi2DoStep: the step from ");
        rps3_sb_display(&b, tc);
        rps3_sb_puts(&b, " s by ");
        rps3_sb_display(&b, h);
        rps3_sb_puts(&b, " s ends at ");
        rps3_sb_display(&b, tc + h);
        rps3_sb_puts(&b, " s: expected a finite end time");
        return RPS3_ERROR;
    }
    if (inst->data.stop_defined && tc + h > inst->data.stop_time + tol) {
        rps3_sb_init(&b, msg, size);
        rps3_sb_puts(&b, "fmi2DoStep: the step from ");
        rps3_sb_display(&b, tc);
        rps3_sb_puts(&b, " s by ");
        rps3_sb_display(&b, h);
        rps3_sb_puts(&b, " s ends after the stop time ");
        rps3_sb_display(&b, inst->data.stop_time);
        rps3_sb_puts(&b, " s");
        return RPS3_ERROR;
    }
    if (current_params(inst, &p, msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    r = ops_of(inst)->do_step(inst, &p, tc, h, msg, size);
    if (r != RPS3_OK) {
        return r;
    }
    inst->data.time = tc + h;
    if (rps3_outputs_at(inst, &p, inst->data.time, out, why, sizeof why) == 0) {
        memcpy(inst->data.last_outputs, out, sizeof out);
    }
    return RPS3_OK;
}

/* ---- Model Exchange ---------------------------------------------------------------------- */

size_t rps3_n_states(const rps3_instance *inst)
{
    return ops_of(inst)->n_states;
}

rps3_result rps3_set_time(rps3_instance *inst, double t, char *msg, size_t size)
{
    if (!isfinite(t)) {
        rps3_sbuf b;
        rps3_sb_init(&b, msg, size);
        rps3_sb_puts(&b, "fmi2SetTime: time = ");
        rps3_sb_display(&b, t);
        rps3_sb_puts(&b, ": expected a finite time");
        return RPS3_ERROR;
    }
    inst->data.time = t;
    return RPS3_OK;
}

rps3_result rps3_get_event_indicators(rps3_instance *inst, size_t ni, char *msg, size_t size)
{
    (void)inst;
    if (ni != 0) {
        rps3_msg(msg, size,
                 "fmi2GetEventIndicators: ni = %lu: this FMU has no event indicators "
                 "(numberOfEventIndicators = 0)",
                 (unsigned long)ni);
        return RPS3_ERROR;
    }
    return RPS3_OK;
}

rps3_result rps3_completed_integrator_step(rps3_instance *inst, int *terminate, char *msg,
                                           size_t size)
{
    rps3_params p;
    double out[RPS3_N_OUTPUT_SLOTS];
    char why[RPS3_MSG_MAX];
    *terminate = 0;
    if (current_params(inst, &p, msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    if (rps3_outputs_at(inst, &p, inst->data.time, out, why, sizeof why)) {
        rps3_msg(msg, size,
                 "fmi2CompletedIntegratorStep: %s; the simulation must end (terminateSimulation "
                 "= fmi2True)",
                 why);
        *terminate = 1;
        return RPS3_OK;
    }
    memcpy(inst->data.last_outputs, out, sizeof out);
    return RPS3_OK;
}

/* ---- directional derivatives ----------------------------------------------------------- */

/* The index of a forward FMU's continuous state z .. gammad (variables.rs `states`: the
 * output of that motion slot, not the der() local of the same slot), or -1. */
static int state_of_vr(const rps3_instance *inst, fmi2ValueReference vr)
{
    const rps3_var *v = rps3_var_of(inst, vr);
    int k;
    if (v == NULL || v->role != RPS3_ROLE_OUTPUT || v->causality != RPS3_OUTPUT) {
        return -1;
    }
    k = (int)v->index - RPS3_SLOT_MOTION;
    return k >= 0 && (size_t)k < rps3_n_states(inst) ? k : -1;
}

/* fmi2GetDirectionalDerivative: dv_unknown = J dv_known, J the exact Jacobian of the outputs
 * with respect to the knowns (the inputs; in Model Exchange also the continuous states) at the
 * current time, state and inputs. One call of a tangent kernel gives the derivative of every
 * output along the seed direction: the symbolic generator differentiated the model along
 * (ds, dw) (inverse FMU: the motion inputs and the external wrench) or (dq, dqd, dF, dw)
 * (forward FMU), MODEL.md section 13; no finite differences. The hydraulic quantities follow by
 * the chain rule on the branch their values use. A refused state is a discard (nothing is
 * written). */
rps3_result rps3_directional_derivative(rps3_instance *inst, const fmi2ValueReference *unknown,
                                        size_t n_unknown, const fmi2ValueReference *known,
                                        size_t n_known, const double *dv_known,
                                        double *dv_unknown, char *msg, size_t size)
{
    static const char *const F = "fmi2GetDirectionalDerivative";
    /* The direction: motion inputs (inverse), continuous states (forward, Model Exchange),
     * forces (forward), wrench (both). */
    rps3_seed seed;
    double d[RPS3_N_OUTPUT_SLOTS] = {0};
    double t = inst->data.time, out[RPS3_N_OUTPUT_SLOTS];
    rps3_params p, ld;
    char why[RPS3_MSG_MAX];
    size_t i;
    rps3_sbuf b;
    memset(&seed, 0, sizeof seed);
    for (i = 0; i < n_known; i++) {
        const rps3_var *v = variable(inst, known[i], msg, size);
        int state;
        double dv = dv_known[i];
        if (v == NULL) {
            return RPS3_ERROR;
        }
        state = state_of_vr(inst, known[i]);
        if (!(v->role == RPS3_ROLE_MOTION || v->role == RPS3_ROLE_WRENCH ||
              v->role == RPS3_ROLE_FORCE || (state >= 0 && inst->interface == RPS3_ME))) {
            rps3_msg(msg, size,
                     "%s: %s (value reference %u) is not a known: the knowns are %s (derivatives "
                     "with respect to parameters are not provided)",
                     F, v->name, known[i],
                     inst->interface == RPS3_ME ? "the inputs and the continuous states"
                                                : "the inputs");
            return RPS3_ERROR;
        }
        if (!isfinite(dv)) {
            rps3_sb_init(&b, msg, size);
            rps3_sb_printf(&b, "%s: dvKnown for %s = ", F, v->name);
            rps3_sb_display(&b, dv);
            rps3_sb_puts(&b, ": expected a finite number");
            return RPS3_ERROR;
        }
        if (v->role == RPS3_ROLE_MOTION) {
            seed.ds[v->index] += dv;
        } else if (v->role == RPS3_ROLE_WRENCH) {
            seed.dw[v->index] += dv;
        } else if (v->role == RPS3_ROLE_FORCE) {
            seed.df[v->index] += dv;
        } else {
            seed.dx[state] += dv;
        }
    }
    for (i = 0; i < n_unknown; i++) {
        const rps3_var *v = variable(inst, unknown[i], msg, size);
        if (v == NULL) {
            return RPS3_ERROR;
        }
        if (v->role != RPS3_ROLE_OUTPUT) {
            rps3_msg(msg, size,
                     "%s: %s (value reference %u) is not an output: the unknowns are the outputs",
                     F, v->name, unknown[i]);
            return RPS3_ERROR;
        }
    }
    if (rps3_checked_params(inst, &p, msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    if (rps3_outputs_at(inst, &p, t, out, why, sizeof why)) {
        rps3_msg(msg, size, "%s: %s", F, why);
        return RPS3_DISCARD;
    }
    if (rps3_loaded(inst, &p, &ld, why, sizeof why)) {
        rps3_sb_init(&b, msg, size);
        rps3_sb_printf(&b, "%s: at t = ", F);
        rps3_sb_display(&b, t);
        rps3_sb_printf(&b, " s %s", why);
        return RPS3_DISCARD;
    }
    ops_of(inst)->tangent(inst, &ld, t, out, &seed, d);
    for (i = 0; i < n_unknown; i++) {
        const rps3_var *v = rps3_var_of(inst, unknown[i]);
        if (!isfinite(d[v->index])) {
            rps3_sb_init(&b, msg, size);
            rps3_sb_printf(&b, "%s: at t = ", F);
            rps3_sb_display(&b, t);
            rps3_sb_printf(&b, " s the derivative of %s is not finite; the state is out of range",
                           v->name);
            return RPS3_DISCARD;
        }
    }
    for (i = 0; i < n_unknown; i++) {
        dv_unknown[i] = d[rps3_var_of(inst, unknown[i])->index];
    }
    return RPS3_OK;
}
