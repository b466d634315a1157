/* The models of the rpsgen C FMU runtime: the values by role, the outputs, the RK4
 * integrator of the forward FMU, Model Exchange and the exact directional derivatives.
 * A port of fmu/src/instance.rs, fmu/src/model.rs and fmu/src/derivatives.rs of the Rust
 * runtime; every kernel call is followed by the checks of rps3-generated's safe API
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

#include "rps3_fmu.h"

#if defined(__GNUC__)
#define RPS3_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define RPS3_PRINTF(f, a)
#endif

/* ---- constants of rps3-model -------------------------------------------------------------- */

/* rps3_model::DET_JA_MIN (model/src/output.rs). */
static const double DET_JA_MIN = 1e-6;
static const double PI = 3.14159265358979323846;
/* The home pose inside the flat limits (rps3_model::LIMIT_NAMES: limits.home[1..3]). */
enum { LIMIT_HOME = 8 };
/* The number of values of State::to_array and of the forward FMU's continuous states. */
enum { N_STATE = 9, N_X = 6 };
/* rps3_model::STATE_NAMES. */
static const char *const STATE_NAMES[N_STATE] = {"z",  "beta",  "gamma",  "zd",     "betad",
                                                 "gammad", "zdd", "betadd", "gammadd"};
static const char *const FORCE_NAMES[3] = {"F1", "F2", "F3"};
/* The jacobians kernel: dF/dq, dF/dqd, M (27 values), then L1..3 and det JA. */
enum { N_JACOBIANS = 27, N_LINEARIZATION = 54 };

/* ---- messages: a bounded string builder and Rust's float formatting -------------------------- */

typedef struct {
    char *buf;
    size_t size;
    size_t len;
} sbuf;

static void sb_init(sbuf *b, char *buf, size_t size)
{
    b->buf = buf;
    b->size = size;
    b->len = 0;
    if (size > 0) {
        buf[0] = '\0';
    }
}

static void sb_puts(sbuf *b, const char *s)
{
    if (b->size == 0) {
        return;
    }
    while (*s != '\0' && b->len + 1 < b->size) {
        b->buf[b->len++] = *s++;
    }
    b->buf[b->len] = '\0';
}

static void sb_printf(sbuf *b, const char *fmt, ...) RPS3_PRINTF(2, 3);
static void sb_printf(sbuf *b, const char *fmt, ...)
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
static void sb_display(sbuf *b, double x)
{
    char buf[RPS3_F64_BUF];
    sb_puts(b, rps3_fmt_f64(buf, x, RPS3_FMT_DISPLAY));
}

static void sb_exp(sbuf *b, double x)
{
    char buf[RPS3_F64_BUF];
    sb_puts(b, rps3_fmt_f64(buf, x, RPS3_FMT_EXP));
}

static void sb_debug(sbuf *b, double x)
{
    char buf[RPS3_F64_BUF];
    sb_puts(b, rps3_fmt_f64(buf, x, RPS3_FMT_DEBUG));
}

/* Rust's `{:?}` of an [f64; n]: "[0.3, 0.0, 1e-7]". */
static void sb_debug_array(sbuf *b, const double *x, size_t n)
{
    size_t i;
    sb_puts(b, "[");
    for (i = 0; i < n; i++) {
        if (i > 0) {
            sb_puts(b, ", ");
        }
        sb_debug(b, x[i]);
    }
    sb_puts(b, "]");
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
static double role_value(const rps3_instance *inst, int role, int index)
{
    const rps3_var *v = var_of_role(inst, role, index);
    return v != NULL ? inst->data.values[v->vr] : 0.0;
}

static const char *role_name(const rps3_instance *inst, int role, int index)
{
    const rps3_var *v = var_of_role(inst, role, index);
    return v != NULL ? v->name : "?";
}

static const char *model_id(const rps3_instance *inst)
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
        sbuf b;
        sb_init(&b, msg, size);
        sb_printf(&b, "unknown value reference %u: %s has value references 0 to %u", vr,
                  model_id(inst), max_vr(inst));
    }
    return v;
}

/* Instance::typed. */
static const rps3_var *typed(const rps3_instance *inst, fmi2ValueReference vr, int type,
                             const char *func, char *msg, size_t size)
{
    const rps3_var *v = variable(inst, vr, msg, size);
    if (v != NULL && v->type != type) {
        sbuf b;
        sb_init(&b, msg, size);
        sb_printf(&b, "%s: value reference %u (%s) is a %s variable, not %s", func, vr, v->name,
                  type_name(v->type), type_name(type));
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
static int check_finite(const double *x, const char *const *names, size_t n, char *err,
                        size_t size)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (!isfinite(x[i])) {
            sbuf b;
            sb_init(&b, err, size);
            sb_printf(&b, "non-finite input: %s = ", names[i]);
            sb_display(&b, x[i]);
            return 1;
        }
    }
    return 0;
}

/* check_output: "the result is not finite ({name} = {value}); the state is out of range";
 * `names` NULL: every value is called `name`. */
static int check_output(const double *x, const char *const *names, const char *name, size_t n,
                        char *err, size_t size)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (!isfinite(x[i])) {
            sbuf b;
            sb_init(&b, err, size);
            sb_printf(&b, "the result is not finite (%s = ", names != NULL ? names[i] : name);
            sb_display(&b, x[i]);
            sb_puts(&b, "); the state is out of range");
            return 1;
        }
    }
    return 0;
}

/* check_pose: the workspace, then positive leg lengths, then |det JA| >= DET_JA_MIN. */
static int check_pose(const rps3_params *p, const double q[3], double det_ja,
                      const double leg_len[3], char *err, size_t size)
{
    int i;
    sbuf b;
    if (rps3_workspace_check(p, q, leg_len, det_ja, err, size) != RPS3_OK) {
        return 1;
    }
    for (i = 0; i < 3; i++) {
        if (!(leg_len[i] > 0.0)) {
            sb_init(&b, err, size);
            sb_printf(&b, "leg %d has non-positive length ", i + 1);
            sb_display(&b, leg_len[i]);
            sb_puts(&b, " m");
            return 1;
        }
    }
    if (!(fabs(det_ja) >= DET_JA_MIN)) {
        sb_init(&b, err, size);
        sb_puts(&b, "singular pose: |det JA| = ");
        sb_exp(&b, det_ja);
        sb_puts(&b, " m^2 is below the threshold ");
        sb_exp(&b, DET_JA_MIN);
        return 1;
    }
    return 0;
}

static int check_det_m(double det_m, char *err, size_t size)
{
    if (!(fabs(det_m) > 0.0)) {
        sbuf b;
        sb_init(&b, err, size);
        sb_puts(&b, "singular mass matrix: det M = ");
        sb_exp(&b, det_m);
        return 1;
    }
    return 0;
}

/* check_inverse: finite state, the pose, finite output (rps3_generated::check_inverse). */
static int check_inverse(const rps3_params *p, const double s[N_STATE],
                         const double out[RPS3_N_INVERSE_OUT], char *err, size_t size)
{
    if (check_finite(s, STATE_NAMES, N_STATE, err, size)) {
        return 1;
    }
    if (check_pose(p, s, out[RPS3_OUT_DET_JA], out + RPS3_OUT_LEG_LEN, err, size)) {
        return 1;
    }
    /* INVERSE_OUT_NAMES are the names of the first output slots. */
    return check_output(out, rps3_slot_names, NULL, RPS3_N_INVERSE_OUT, err, size);
}

/* rps3_generated::inverse_dynamics. */
static int eval_inverse(const rps3_params *p, const double s[N_STATE],
                        double out[RPS3_N_INVERSE_OUT], char *err, size_t size)
{
    rps3_kernel_inverse(p->set.model, s, out);
    return check_inverse(p, s, out, err, size);
}

/* rps3_model::Hydraulics::evaluate (MODEL.md section 12) into HydraulicOutput::to_array. */
static void hydraulic_areas(const double h[RPS3_N_HYDRAULIC_PARAMS], double *a_cap,
                            double *a_ann)
{
    double d_b = h[0], d_r = h[1];
    *a_cap = PI * d_b * d_b / 4.0;
    *a_ann = PI * (d_b * d_b - d_r * d_r) / 4.0;
}

static void hydraulics_evaluate(const rps3_param_set *set, const double f[3], const double ld[3],
                                double out[RPS3_N_HYDRAULIC_OUT])
{
    double a_cap, a_ann, p_t = set->hydraulics[2];
    int i;
    hydraulic_areas(set->hydraulics, &a_cap, &a_ann);
    for (i = 0; i < 3; i++) {
        double pr, side;
        if (f[i] >= 0.0) {
            pr = (f[i] + p_t * a_ann) / a_cap;
            side = 1.0;
        } else {
            pr = (-f[i] + p_t * a_cap) / a_ann;
            side = -1.0;
        }
        out[RPS3_HYD_PRESSURE + i] = pr;
        out[RPS3_HYD_SIDE + i] = side;
        out[RPS3_HYD_FLOW + i] = ld[i] >= 0.0 ? a_cap * ld[i] : a_ann * -ld[i];
        out[RPS3_HYD_POWER + i] = f[i] * ld[i];
        out[RPS3_HYD_MARGIN + i] = set->has_supply ? set->hydraulics[3] - pr : NAN;
    }
}

/* rps3_generated::design_outputs into DesignOutput::to_array. */
static int eval_design(const rps3_params *p, const double s[N_STATE],
                       double out[RPS3_N_DESIGN_OUT], char *err, size_t size)
{
    int i;
    rps3_kernel_design(p->set.model, s, out);
    if (check_inverse(p, s, out, err, size)) {
        return 1;
    }
    if (check_output(out + RPS3_SLOT_REACTIONS, rps3_slot_names + RPS3_SLOT_REACTIONS, NULL,
                     RPS3_N_REACTIONS, err, size)) {
        return 1;
    }
    if (p->set.has_hydraulics) {
        hydraulics_evaluate(&p->set, out + RPS3_OUT_FORCE, out + RPS3_OUT_LEG_RATE,
                            out + RPS3_SLOT_HYDRAULICS);
    } else {
        for (i = 0; i < RPS3_N_HYDRAULIC_OUT; i++) {
            out[RPS3_SLOT_HYDRAULICS + i] = NAN;
        }
    }
    return 0;
}



/* rps3_generated::forward_dynamics: qdd of the forces. */
static int eval_accel(const rps3_params *p, const double q[3], const double qd[3],
                      const double force[3], double qdd[3], char *err, size_t size)
{
    double o[RPS3_KERNEL_FORWARD_OUT_LEN];
    rps3_kernel_forward(p->set.model, q, qd, force, o);
    if (check_finite(force, FORCE_NAMES, 3, err, size) ||
        check_finite(q, STATE_NAMES, 3, err, size) ||
        check_finite(qd, STATE_NAMES + 3, 3, err, size)) {
        return 1;
    }
    /* out: qdd[0..3], M[3..12], h[12..15], L[15..18], det JA [18], det M [19]. */
    if (check_pose(p, q, o[18], o + 15, err, size) ||
        check_output(o + 3, NULL, "M", 9, err, size) ||
        check_output(o + 12, NULL, "h", 3, err, size) || check_det_m(o[19], err, size) ||
        check_output(o, STATE_NAMES + 6, NULL, 3, err, size)) {
        return 1;
    }
    qdd[0] = o[0];
    qdd[1] = o[1];
    qdd[2] = o[2];
    return 0;
}

/* model::check_state: (q, qd) evaluated at rest. */
static int check_state(const rps3_params *p, const double x[N_X],
                       double out[RPS3_N_INVERSE_OUT], char *err, size_t size)
{
    double s[N_STATE] = {0};
    int i;
    for (i = 0; i < N_X; i++) {
        s[i] = x[i];
    }
    return eval_inverse(p, s, out, err, size);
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
    sbuf b;
    size_t i;
    int problems = 0;
    sb_init(&b, msg, size);
    for (i = 0; i < inst->n_vars; i++) {
        const rps3_var *v = &inst->vars[i];
        double x;
        if (!present(inst, v)) {
            continue;
        }
        x = inst->data.values[v->vr];
        if (v->role == RPS3_ROLE_INTEGRATOR_STEP && !(x > 0.0 && isfinite(x))) {
            sb_puts(&b, problems++ ? "; " : "invalid parameters: ");
            sb_puts(&b, "integrator_step = ");
            sb_display(&b, x);
            sb_puts(&b, ": expected a finite step > 0 s");
        } else if (v->role == RPS3_ROLE_TRAJECTORY && x != 0.0 && x != 1.0) {
            sb_puts(&b, problems++ ? "; " : "invalid parameters: ");
            sb_puts(&b, "trajectory = ");
            sb_display(&b, x);
            sb_puts(&b, ": expected 0 or 1");
        }
    }
    return problems ? RPS3_ERROR : RPS3_OK;
}

/* Both: the validated parameters and the instance's own checks (Instance::outputs). */
static rps3_result checked_params(rps3_instance *inst, rps3_params *p, char *msg,
                                  size_t size)
{
    if (current_params(inst, p, msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    return check_own_parameters(inst, msg, size);
}

static void wrench(const rps3_instance *inst, double u[6])
{
    int k;
    for (k = 0; k < 6; k++) {
        u[k] = role_value(inst, RPS3_ROLE_WRENCH, k);
    }
}

static void forces(const rps3_instance *inst, double f[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        f[k] = role_value(inst, RPS3_ROLE_FORCE, k);
    }
}

/* Instance::loaded: the parameters with the external-wrench inputs added to the platform's
 * external force and torque; nonzero (a refusal, the reason in err) when a sum is not
 * finite. */
static int loaded(const rps3_instance *inst, const rps3_params *p, rps3_params *out, char *err,
                  size_t size)
{
    double u[6];
    load_indices ix;
    rps3_param_set set;
    int k;
    wrench(inst, u);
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
            sbuf b;
            sb_init(&b, err, size);
            sb_printf(&b, "the input %s = ", role_name(inst, RPS3_ROLE_WRENCH, k));
            sb_debug(&b, u[k]);
            sb_printf(&b, " added to platform.%s[%d] = ",
                      k < 3 ? "external_force" : "external_torque", k % 3 + 1);
            sb_debug(&b, p->set.model[ix.load[k]]);
            sb_puts(&b, " gives ");
            sb_debug(&b, sum);
            sb_puts(&b, ": expected a finite load");
            return 1;
        }
    }
    {
        char why[RPS3_MSG_MAX];
        if (rps3_fmu_params_validate(&set, out, why, sizeof why) != RPS3_OK) {
            sbuf b;
            sb_init(&b, err, size);
            sb_puts(&b, "the external-wrench inputs make the parameters invalid: ");
            sb_puts(&b, why);
            return 1;
        }
    }
    return 0;
}


/* ---- states and outputs ------------------------------------------------------------------ */

static int is_forward(const rps3_instance *inst)
{
    return inst->kind == RPS3_KIND_FORWARD;
}

/* Instance::start_state. */
static void start_state(const rps3_instance *inst, double x[N_X])
{
    int i;
    for (i = 0; i < N_X; i++) {
        x[i] = is_forward(inst) ? role_value(inst, RPS3_ROLE_START_STATE, i) : 0.0;
    }
}

/* Instance::forward_state: the start parameters until initialization ends. */
static void forward_state(const rps3_instance *inst, double x[N_X])
{
    if (inst->mode == RPS3_MODE_INSTANTIATED || inst->mode == RPS3_MODE_INITIALIZATION) {
        start_state(inst, x);
    } else {
        memcpy(x, inst->data.x, sizeof inst->data.x);
    }
}

static int trajectory_mode(const rps3_instance *inst)
{
    return role_value(inst, RPS3_ROLE_TRAJECTORY, 0) == 1.0;
}

/* rps3_model::PaperTrajectory::state. */
static void paper_state(double z0, double ab, double ag, double w, double t, double s[N_STATE])
{
    double sn = sin(w * t), c = cos(w * t);
    s[0] = z0;
    s[1] = ab * sn;
    s[2] = ag * c;
    s[3] = 0.0;
    s[4] = ab * w * c;
    s[5] = -ag * w * sn;
    s[6] = 0.0;
    s[7] = -ab * w * w * sn;
    s[8] = -ag * w * w * c;
}

/* Instance::inverse_state: the motion the inverse FMU evaluates at time t. */
static void inverse_state(const rps3_instance *inst, double t, double s[N_STATE])
{
    int i;
    if (trajectory_mode(inst)) {
        if (inst->data.motion != NULL) {
            rps3_motion_state(inst->data.motion, t, s);
            return;
        }
        paper_state(role_value(inst, RPS3_ROLE_PAPER, 0), role_value(inst, RPS3_ROLE_PAPER, 1),
                    role_value(inst, RPS3_ROLE_PAPER, 2), role_value(inst, RPS3_ROLE_PAPER, 3),
                    t, s);
        return;
    }
    for (i = 0; i < N_STATE; i++) {
        s[i] = role_value(inst, RPS3_ROLE_MOTION, i);
    }
}

/* instance.rs `slots`: DesignOutput::to_array then State::to_array, the slots no variable
 * shows 0; a refusal when a shown one is not finite. */
static int make_slots(const rps3_instance *inst, const double s[N_STATE],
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
            sbuf b;
            sb_init(&b, err, size);
            sb_puts(&b, "at t = ");
            sb_display(&b, t);
            sb_printf(&b, " s %s = ", v != NULL ? v->name : "an output");
            sb_display(&b, out[i]);
            sb_puts(&b, " is not finite; the state is out of range");
            return 1;
        }
    }
    return 0;
}

/* instance.rs `kinematic`: the design outputs of a state's kinematics. */
static void kinematic(const double inv[RPS3_N_INVERSE_OUT], double design[RPS3_N_DESIGN_OUT])
{
    int i;
    for (i = 0; i < RPS3_N_DESIGN_OUT; i++) {
        design[i] = i < RPS3_N_INVERSE_OUT ? inv[i] : 0.0;
    }
}

/* instance.rs `home_outputs`: the outputs at the home pose at rest (zeros if that fails). */
static void home_outputs(const rps3_instance *inst, const rps3_params *p,
                         double out[RPS3_N_OUTPUT_SLOTS])
{
    double s[N_STATE] = {0}, design[RPS3_N_DESIGN_OUT], inv[RPS3_N_INVERSE_OUT];
    char err[RPS3_MSG_MAX];
    int i, failed;
    for (i = 0; i < 3; i++) {
        s[i] = p->set.limits[LIMIT_HOME + i];
    }
    if (is_forward(inst)) {
        failed = eval_inverse(p, s, inv, err, sizeof err);
        if (!failed) {
            kinematic(inv, design);
        }
    } else {
        failed = eval_design(p, s, design, err, sizeof err);
    }
    if (failed || make_slots(inst, s, design, 0.0, out, err, sizeof err)) {
        for (i = 0; i < RPS3_N_OUTPUT_SLOTS; i++) {
            out[i] = 0.0;
        }
    }
}

/* Instance::outputs_at: the outputs at time t with the current state and inputs; nonzero
 * (the reason in err) when that state is refused. */
static int outputs_at(const rps3_instance *inst, const rps3_params *p, double t,
                      double out[RPS3_N_OUTPUT_SLOTS], char *err, size_t size)
{
    rps3_params ld;
    char why[RPS3_MSG_MAX];
    double design[RPS3_N_DESIGN_OUT];
    sbuf b;
    if (loaded(inst, p, &ld, why, sizeof why)) {
        sb_init(&b, err, size);
        sb_puts(&b, "at t = ");
        sb_display(&b, t);
        sb_puts(&b, " s ");
        sb_puts(&b, why);
        return 1;
    }
    if (!is_forward(inst)) {
        double s[N_STATE];
        inverse_state(inst, t, s);
        if (eval_design(&ld, s, design, why, sizeof why)) {
            sb_init(&b, err, size);
            sb_puts(&b, "at t = ");
            sb_display(&b, t);
            sb_puts(&b, " s ");
            if (trajectory_mode(inst) && inst->data.motion != NULL) {
                sb_printf(&b, "the motion file %s (trajectory = 1) gives the motion",
                          rps3_motion_path(inst->data.motion));
            } else if (trajectory_mode(inst)) {
                sb_puts(&b, "the built-in trajectory (trajectory = 1) gives the motion");
            } else {
                sb_puts(&b, "the inputs give the motion");
            }
            sb_puts(&b, " (z, beta, gamma, zd, betad, gammad, zdd, betadd, gammadd) = ");
            sb_debug_array(&b, s, N_STATE);
            sb_puts(&b, ", which is refused: ");
            sb_puts(&b, why);
            return 1;
        }
        return make_slots(inst, s, design, t, out, err, size);
    } else {
        double x[N_X], f[3], inv[RPS3_N_INVERSE_OUT], s[N_STATE];
        forward_state(inst, x);
        forces(inst, f);
        if (check_state(p, x, inv, why, sizeof why)) {
            sb_init(&b, err, size);
            sb_puts(&b, "at t = ");
            sb_display(&b, t);
            sb_puts(&b, " s the state (z, beta, gamma, zd, betad, gammad) = ");
            sb_debug_array(&b, x, N_X);
            sb_puts(&b, " is refused: ");
            sb_puts(&b, why);
            return 1;
        }
        memcpy(s, x, sizeof x);
        if (eval_accel(&ld, x, x + 3, f, s + 6, why, sizeof why)) {
            double u[6];
            wrench(inst, u);
            sb_init(&b, err, size);
            sb_puts(&b, "at t = ");
            sb_display(&b, t);
            sb_puts(&b, " s the forward dynamics at (q, qd) = ");
            sb_debug_array(&b, x, N_X);
            sb_puts(&b, ", F = ");
            sb_debug_array(&b, f, 3);
            sb_puts(&b, ", external wrench ");
            sb_debug_array(&b, u, 6);
            sb_puts(&b, " cannot be evaluated: ");
            sb_puts(&b, why);
            return 1;
        }
        kinematic(inv, design);
        return make_slots(inst, s, design, t, out, err, size);
    }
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
    double home[N_STATE] = {0}, hold[3] = {NAN, NAN, NAN}, inv[RPS3_N_INVERSE_OUT];
    char err[RPS3_MSG_MAX];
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
    /* model::holding_forces at the default start state (the home pose at rest). */
    if (eval_inverse(&p, home, inv, err, sizeof err) == 0) {
        for (i = 0; i < 3; i++) {
            hold[i] = inv[RPS3_OUT_FORCE + i];
        }
    }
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
    start_state(inst, inst->data.x);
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
    sbuf b;
    sb_init(&b, msg, size);
    sb_printf(&b,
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
    const rps3_var *v = typed(inst, vr, type, func, msg, size);
    sbuf b;
    if (v == NULL) {
        return NULL;
    }
    if (v->causality == RPS3_OUTPUT || v->causality == RPS3_LOCAL) {
        sb_init(&b, msg, size);
        sb_printf(&b, "%s: %s (value reference %u) is an output; outputs cannot be set", func,
                  v->name, vr);
        return NULL;
    }
    if (v->causality == RPS3_PARAMETER && !fixed_parameter_mode(inst)) {
        fixed_parameter_message(inst, v, vr, func, msg, size);
        return NULL;
    }
    if (v->role == RPS3_ROLE_LIMIT) {
        if (!limit_value_admissible(v->index, value)) {
            sb_init(&b, msg, size);
            sb_printf(&b, "%s: %s = ", func, v->name);
            sb_display(&b, value);
            sb_printf(&b, ": expected %s",
                      isnan(value) ? "a number (-INF or INF for no bound)" : "a finite number");
            return NULL;
        }
    } else if (!isfinite(value)) {
        sb_init(&b, msg, size);
        sb_printf(&b, "%s: %s = ", func, v->name);
        sb_display(&b, value);
        sb_puts(&b, ": expected a finite number");
        return NULL;
    }
    if (v->role == RPS3_ROLE_TRAJECTORY && value != 0.0 && value != 1.0) {
        sb_init(&b, msg, size);
        sb_printf(&b, "%s: trajectory = ", func);
        sb_display(&b, value);
        sb_puts(&b, ": expected 0 (motion from the inputs) or 1 (built-in paper trajectory)");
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
        const rps3_var *v = typed(inst, vr[i], type, func, msg, size);
        if (v == NULL) {
            return RPS3_ERROR;
        }
        any_output |= v->role == RPS3_ROLE_OUTPUT;
    }
    if (any_output) {
        rps3_params p;
        char why[RPS3_MSG_MAX];
        if (checked_params(inst, &p, msg, size) != RPS3_OK) {
            return RPS3_ERROR;
        }
        if (outputs_at(inst, &p, inst->data.time, now, why, sizeof why) == 0) {
            memcpy(inst->data.last_outputs, now, sizeof now);
        } else {
            sbuf b;
            sb_init(&b, msg, size);
            sb_printf(&b, "%s: %s; the outputs keep their last valid values", func, why);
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
        const rps3_var *v = typed(inst, vr[i], RPS3_STRING, func, msg, size);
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
        if (typed(inst, vr[i], RPS3_STRING, func, msg, size) == NULL) {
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
    sbuf b;
    if (!isfinite(start)) {
        sb_init(&b, msg, size);
        sb_puts(&b, "fmi2SetupExperiment: startTime = ");
        sb_display(&b, start);
        sb_puts(&b, ": expected a finite time");
        return RPS3_ERROR;
    }
    if (stop_defined && (isnan(stop) || stop < start)) {
        sb_init(&b, msg, size);
        sb_puts(&b, "fmi2SetupExperiment: stopTime = ");
        sb_display(&b, stop);
        sb_puts(&b, ": expected a time >= startTime = ");
        sb_display(&b, start);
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
    double x[N_X], out[RPS3_N_OUTPUT_SLOTS];
    int from_inputs;
    sbuf b;
    if (pr != RPS3_OK || orr != RPS3_OK) {
        sb_init(&b, msg, size);
        if (pr != RPS3_OK && orr != RPS3_OK) {
            sb_printf(&b, "%s; %s", a, own);
        } else {
            sb_puts(&b, pr != RPS3_OK ? a : own);
        }
        return RPS3_ERROR;
    }
    if (inst->data.motion != NULL) {
        rps3_motion_free(&inst->cb, inst->data.motion);
        inst->data.motion = NULL;
    }
    if (!is_forward(inst) && trajectory_mode(inst) && inst->data.motion_file != NULL &&
        inst->data.motion_file[0] != '\0') {
        inst->data.motion =
            rps3_motion_load(&inst->cb, inst->resources_dir, inst->data.motion_file, &p, msg, size);
        if (inst->data.motion == NULL) {
            return RPS3_ERROR;
        }
    }
    start_state(inst, x);
    if (is_forward(inst)) {
        double inv[RPS3_N_INVERSE_OUT];
        if (check_state(&p, x, inv, why, sizeof why)) {
            sb_init(&b, msg, size);
            sb_puts(&b, "the start state (z_start .. gammad_start) = ");
            sb_debug_array(&b, x, N_X);
            sb_puts(&b, " is refused: ");
            sb_puts(&b, why);
            return RPS3_ERROR;
        }
    }
    from_inputs = !is_forward(inst) && role_value(inst, RPS3_ROLE_TRAJECTORY, 0) == 0.0;
    memcpy(inst->data.x, x, sizeof x);
    inst->mode = inst->interface == RPS3_ME ? RPS3_MODE_EVENT : RPS3_MODE_STEP_COMPLETE;
    if (outputs_at(inst, &p, inst->data.time, out, why, sizeof why) == 0) {
        memcpy(inst->data.last_outputs, out, sizeof out);
    } else if (from_inputs) {
        home_outputs(inst, &p, inst->data.last_outputs);
    } else {
        sb_init(&b, msg, size);
        sb_printf(&b, "the run cannot start: %s", why);
        return RPS3_ERROR;
    }
    return RPS3_OK;
}

rps3_result rps3_set_input_derivatives(rps3_instance *inst, const fmi2ValueReference *vr,
                                       size_t n, const fmi2Integer *order,
                                       const double *values, char *msg, size_t size)
{
    static const char *const F = "fmi2SetRealInputDerivatives";
    size_t i;
    sbuf b;
    if (!is_forward(inst)) {
        rps3_msg(msg, size,
                 "%s: not supported by %s (canInterpolateInputs = false): its outputs depend on "
                 "the inputs at the communication point only",
                 F, model_id(inst));
        return RPS3_ERROR;
    }
    for (i = 0; i < n; i++) {
        const rps3_var *v = typed(inst, vr[i], RPS3_REAL, F, msg, size);
        if (v == NULL) {
            return RPS3_ERROR;
        }
        if (v->role != RPS3_ROLE_FORCE) {
            rps3_msg(msg, size,
                     "%s: %s (value reference %u) is not an input; derivatives can be set for F1, "
                     "F2, F3 only",
                     F, v->name, vr[i]);
            return RPS3_ERROR;
        }
        if (order[i] < 1 || order[i] > 2) {
            rps3_msg(msg, size, "%s: order %d for %s: expected 1 or 2", F, (int)order[i], v->name);
            return RPS3_ERROR;
        }
        if (!isfinite(values[i])) {
            sb_init(&b, msg, size);
            sb_printf(&b, "%s: derivative of order %d of %s = ", F, (int)order[i], v->name);
            sb_display(&b, values[i]);
            sb_puts(&b, ": expected a finite number");
            return RPS3_ERROR;
        }
    }
    for (i = 0; i < n; i++) {
        const rps3_var *v = rps3_var_of(inst, vr[i]);
        inst->data.input_derivs[order[i] - 1][v->index] = values[i];
    }
    return RPS3_OK;
}

/* model::ForceSignal. */
typedef struct {
    double t0;
    double value[3];
    double derivs[2][3];
} force_signal;

static void force_at(const force_signal *s, double t, double f[3])
{
    double dt = t - s->t0;
    int i;
    for (i = 0; i < 3; i++) {
        f[i] = s->value[i] + s->derivs[0][i] * dt + 0.5 * s->derivs[1][i] * dt * dt;
    }
}

/* model::StepError. */
typedef struct {
    double t;
    int stage; /* 1..4: that RK4 stage of a sub-step; 5: the state the step ends in */
    double x[N_X];
    char error[RPS3_MSG_MAX];
} step_error;

/* model.rs `rhs` at one stage; nonzero with e filled when refused. */
static int rk4_stage(const rps3_params *p, const force_signal *sig, int stage, double ts,
                     const double xs[N_X], double k[N_X], step_error *e)
{
    double f[3], qdd[3];
    force_at(sig, ts, f);
    if (eval_accel(p, xs, xs + 3, f, qdd, e->error, sizeof e->error)) {
        e->t = ts;
        e->stage = stage;
        memcpy(e->x, xs, sizeof e->x);
        return 1;
    }
    k[0] = xs[3];
    k[1] = xs[4];
    k[2] = xs[5];
    k[3] = qdd[0];
    k[4] = qdd[1];
    k[5] = qdd[2];
    return 0;
}

static void axpy(const double x[N_X], double a, const double k[N_X], double out[N_X])
{
    int i;
    for (i = 0; i < N_X; i++) {
        out[i] = x[i] + a * k[i];
    }
}

/* model::rk4: classical RK4 from t0 to t0 + h in sub-steps of at most max_step on the grid
 * t0 + k max_step, the last one shortened to land on t0 + h (a remainder below 1e-9
 * max_step merged into the previous sub-step); every stage state and the end state checked. */
static int rk4(const rps3_params *p, const double x0[N_X], double t0, double h, double max_step,
               const force_signal *sig, double x_out[N_X], step_error *e)
{
    double t_end = t0 + h;
    double n_full = floor(h / max_step * (1.0 + 1e-12));
    double rem = h - n_full * max_step;
    double n = (rem > 1e-9 * max_step || n_full == 0.0) ? n_full + 1.0 : n_full;
    double x[N_X], t = t0, kk;
    double inv[RPS3_N_INVERSE_OUT];
    memcpy(x, x0, sizeof x);
    for (kk = 1.0; kk <= n; kk += 1.0) {
        double t_next = kk == n ? t_end : t0 + kk * max_step;
        double dt = t_next - t;
        double k1[N_X], k2[N_X], k3[N_X], k4[N_X], xs[N_X];
        int i;
        if (rk4_stage(p, sig, 1, t, x, k1, e)) {
            return 1;
        }
        axpy(x, dt / 2.0, k1, xs);
        if (rk4_stage(p, sig, 2, t + dt / 2.0, xs, k2, e)) {
            return 1;
        }
        axpy(x, dt / 2.0, k2, xs);
        if (rk4_stage(p, sig, 3, t + dt / 2.0, xs, k3, e)) {
            return 1;
        }
        axpy(x, dt, k3, xs);
        if (rk4_stage(p, sig, 4, t_next, xs, k4, e)) {
            return 1;
        }
        for (i = 0; i < N_X; i++) {
            x[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        t = t_next;
    }
    if (check_state(p, x, inv, e->error, sizeof e->error)) {
        e->t = t_end;
        e->stage = 5;
        memcpy(e->x, x, sizeof x);
        return 1;
    }
    memcpy(x_out, x, sizeof x);
    return 0;
}

static void step_discarded(char *msg, size_t size, double tc, double h, double t, const char *why)
{
    sbuf b;
    sb_init(&b, msg, size);
    sb_puts(&b, "fmi2DoStep: the step from ");
    sb_display(&b, tc);
    sb_puts(&b, " s by ");
    sb_display(&b, h);
    sb_printf(&b, " s is discarded: %s; the FMU stays at t = ", why);
    sb_display(&b, t);
    sb_puts(&b, " s (fmi2LastSuccessfulTime) with its state unchanged; restore an FMU state "
                "saved with fmi2GetFMUstate (fmi2SetFMUstate) to go on");
}

rps3_result rps3_do_step(rps3_instance *inst, double tc, double h, char *msg, size_t size)
{
    double t = inst->data.time;
    double tol = 1e-9 * (1.0 + fabs(t));
    double out[RPS3_N_OUTPUT_SLOTS];
    char why[RPS3_MSG_MAX];
    rps3_params p;
    sbuf b;
    if (!isfinite(tc) || fabs(tc - t) > tol) {
        sb_init(&b, msg, size);
        sb_puts(&b, "fmi2DoStep: currentCommunicationPoint = ");
        sb_display(&b, tc);
        sb_puts(&b, " s does not match the FMU's time ");
        sb_display(&b, t);
        sb_puts(&b, " s (tolerance ");
        sb_exp(&b, tol);
        sb_puts(&b, " s)");
        return RPS3_ERROR;
    }
    if (!(h > 0.0 && isfinite(h))) {
        sb_init(&b, msg, size);
        sb_puts(&b, "fmi2DoStep: communicationStepSize = ");
        sb_display(&b, h);
        sb_puts(&b, " s: expected a finite step > 0");
        return RPS3_ERROR;
    }
    if (!isfinite(tc + h)) {
        sb_init(&b, msg, size);
        sb_puts(&b, "fmi2DoStep: the step from ");
        sb_display(&b, tc);
        sb_puts(&b, " s by ");
        sb_display(&b, h);
        sb_puts(&b, " s ends at ");
        sb_display(&b, tc + h);
        sb_puts(&b, " s: expected a finite end time");
        return RPS3_ERROR;
    }
    if (inst->data.stop_defined && tc + h > inst->data.stop_time + tol) {
        sb_init(&b, msg, size);
        sb_puts(&b, "fmi2DoStep: the step from ");
        sb_display(&b, tc);
        sb_puts(&b, " s by ");
        sb_display(&b, h);
        sb_puts(&b, " s ends after the stop time ");
        sb_display(&b, inst->data.stop_time);
        sb_puts(&b, " s");
        return RPS3_ERROR;
    }
    if (current_params(inst, &p, msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    if (is_forward(inst)) {
        double max_step = role_value(inst, RPS3_ROLE_INTEGRATOR_STEP, 0);
        double sub_steps = ceil(h / max_step);
        force_signal sig;
        rps3_params ld;
        step_error e;
        double x[N_X];
        /* A step of more sub-steps than this would hang the host; such a ratio is a mistake
         * in the settings, named in the error. */
        if (!(sub_steps <= RPS3_MAX_SUB_STEPS)) {
            sb_init(&b, msg, size);
            sb_puts(&b, "fmi2DoStep: communicationStepSize = ");
            sb_display(&b, h);
            sb_puts(&b, " s with integrator_step = ");
            sb_exp(&b, max_step);
            sb_puts(&b, " s needs ");
            sb_exp(&b, sub_steps);
            sb_puts(&b, " RK4 sub-steps: at most ");
            sb_exp(&b, RPS3_MAX_SUB_STEPS);
            sb_puts(&b, "; raise integrator_step or shorten the step");
            return RPS3_ERROR;
        }
        sig.t0 = tc;
        forces(inst, sig.value);
        memcpy(sig.derivs, inst->data.input_derivs, sizeof sig.derivs);
        if (loaded(inst, &p, &ld, why, sizeof why)) {
            step_discarded(msg, size, tc, h, t, why);
            return RPS3_DISCARD;
        }
        if (rk4(&ld, inst->data.x, tc, h, max_step, &sig, x, &e)) {
            sb_init(&b, why, sizeof why);
            sb_puts(&b, "at t = ");
            sb_display(&b, e.t);
            if (e.stage == 5) {
                sb_puts(&b, " s (the state the step ends in)");
            } else {
                sb_printf(&b, " s (RK4 stage %d)", e.stage);
            }
            sb_puts(&b, " the state (z, beta, gamma, zd, betad, gammad) = ");
            sb_debug_array(&b, e.x, N_X);
            sb_puts(&b, " is refused: ");
            sb_puts(&b, e.error);
            step_discarded(msg, size, tc, h, t, why);
            return RPS3_DISCARD;
        }
        memcpy(inst->data.x, x, sizeof x);
        memset(inst->data.input_derivs, 0, sizeof inst->data.input_derivs);
    } else if (outputs_at(inst, &p, tc + h, out, why, sizeof why)) {
        /* The inverse FMU holds its inputs over the step (or follows its trajectory to the
         * end of the step): the motion at the end must be inside the workspace. */
        step_discarded(msg, size, tc, h, t, why);
        return RPS3_DISCARD;
    }
    inst->data.time = tc + h;
    if (outputs_at(inst, &p, inst->data.time, out, why, sizeof why) == 0) {
        memcpy(inst->data.last_outputs, out, sizeof out);
    }
    return RPS3_OK;
}

/* ---- Model Exchange ---------------------------------------------------------------------- */

size_t rps3_n_states(const rps3_instance *inst)
{
    return is_forward(inst) ? N_X : 0;
}

static rps3_result check_nx(const rps3_instance *inst, size_t nx, const char *func, char *msg,
                            size_t size)
{
    size_t n = rps3_n_states(inst);
    if (nx != n) {
        rps3_msg(msg, size, "%s: nx = %lu: %s has %lu continuous states%s", func,
                 (unsigned long)nx, model_id(inst), (unsigned long)n,
                 n > 0 ? " (z, beta, gamma, zd, betad, gammad)" : "");
        return RPS3_ERROR;
    }
    return RPS3_OK;
}

rps3_result rps3_set_time(rps3_instance *inst, double t, char *msg, size_t size)
{
    if (!isfinite(t)) {
        sbuf b;
        sb_init(&b, msg, size);
        sb_puts(&b, "fmi2SetTime: time = ");
        sb_display(&b, t);
        sb_puts(&b, ": expected a finite time");
        return RPS3_ERROR;
    }
    inst->data.time = t;
    return RPS3_OK;
}

rps3_result rps3_set_states(rps3_instance *inst, const double *x, size_t nx, char *msg,
                            size_t size)
{
    size_t i;
    if (check_nx(inst, nx, "fmi2SetContinuousStates", msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    for (i = 0; i < nx; i++) {
        inst->data.x[i] = x[i];
    }
    return RPS3_OK;
}

rps3_result rps3_get_states(rps3_instance *inst, double *x, size_t nx, char *msg, size_t size)
{
    double s[N_X];
    size_t i;
    if (check_nx(inst, nx, "fmi2GetContinuousStates", msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    forward_state(inst, s);
    for (i = 0; i < nx; i++) {
        x[i] = s[i];
    }
    return RPS3_OK;
}

rps3_result rps3_get_nominals(rps3_instance *inst, double *x, size_t nx, char *msg,
                              size_t size)
{
    size_t i;
    if (check_nx(inst, nx, "fmi2GetNominalsOfContinuousStates", msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    for (i = 0; i < nx; i++) {
        x[i] = 1.0;
    }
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

rps3_result rps3_get_derivatives(rps3_instance *inst, double *dx, size_t nx, char *msg,
                                 size_t size)
{
    rps3_params p;
    double out[RPS3_N_OUTPUT_SLOTS];
    char why[RPS3_MSG_MAX];
    size_t i;
    if (check_nx(inst, nx, "fmi2GetDerivatives", msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    if (nx == 0) {
        return RPS3_OK;
    }
    if (checked_params(inst, &p, msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    if (outputs_at(inst, &p, inst->data.time, out, why, sizeof why)) {
        rps3_msg(msg, size, "fmi2GetDerivatives: %s", why);
        return RPS3_DISCARD;
    }
    for (i = 0; i < nx; i++) {
        dx[i] = out[RPS3_SLOT_MOTION + 3 + i];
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
    if (outputs_at(inst, &p, inst->data.time, out, why, sizeof why)) {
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
    if (!is_forward(inst) || v == NULL || v->role != RPS3_ROLE_OUTPUT ||
        v->causality != RPS3_OUTPUT) {
        return -1;
    }
    k = (int)v->index - RPS3_SLOT_MOTION;
    return k >= 0 && k < N_X ? k : -1;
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
    double ds[N_STATE] = {0}, dx[N_X] = {0}, df[3] = {0}, dw[6] = {0};
    double d[RPS3_N_OUTPUT_SLOTS] = {0};
    double t = inst->data.time, out[RPS3_N_OUTPUT_SLOTS];
    double s[N_STATE], x[N_X], f[3];
    double tangent[RPS3_KERNEL_FORWARD_TANGENT_OUT_LEN > RPS3_KERNEL_DESIGN_TANGENT_OUT_LEN
                       ? RPS3_KERNEL_FORWARD_TANGENT_OUT_LEN
                       : RPS3_KERNEL_DESIGN_TANGENT_OUT_LEN];
    rps3_params p, ld;
    char why[RPS3_MSG_MAX];
    size_t i;
    int k;
    sbuf b;
    for (i = 0; i < n_known; i++) {
        const rps3_var *v = variable(inst, known[i], msg, size);
        int state;
        double seed = dv_known[i];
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
        if (!isfinite(seed)) {
            sb_init(&b, msg, size);
            sb_printf(&b, "%s: dvKnown for %s = ", F, v->name);
            sb_display(&b, seed);
            sb_puts(&b, ": expected a finite number");
            return RPS3_ERROR;
        }
        if (v->role == RPS3_ROLE_MOTION) {
            ds[v->index] += seed;
        } else if (v->role == RPS3_ROLE_WRENCH) {
            dw[v->index] += seed;
        } else if (v->role == RPS3_ROLE_FORCE) {
            df[v->index] += seed;
        } else {
            dx[state] += seed;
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
    if (checked_params(inst, &p, msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    if (outputs_at(inst, &p, t, out, why, sizeof why)) {
        rps3_msg(msg, size, "%s: %s", F, why);
        return RPS3_DISCARD;
    }
    if (loaded(inst, &p, &ld, why, sizeof why)) {
        sb_init(&b, msg, size);
        sb_printf(&b, "%s: at t = ", F);
        sb_display(&b, t);
        sb_printf(&b, " s %s", why);
        return RPS3_DISCARD;
    }
    if (!is_forward(inst)) {
        /* In trajectory mode the motion inputs are ignored: nothing depends on them. */
        if (role_value(inst, RPS3_ROLE_TRAJECTORY, 0) != 0.0) {
            for (k = 0; k < N_STATE; k++) {
                ds[k] = 0.0;
            }
        }
        /* The point was evaluated and checked by outputs_at: its forces and leg rates are
         * the slots the hydraulic chain rule needs. */
        inverse_state(inst, t, s);
        rps3_kernel_design_tangent(ld.set.model, s, ds, dw, tangent);
        /* The design outputs (forces, kinematics, reactions) in DesignOutput order. */
        memcpy(d, tangent, (RPS3_N_INVERSE_OUT + RPS3_N_REACTIONS) * sizeof d[0]);
        if (ld.set.has_hydraulics) {
            double a_cap, a_ann;
            hydraulic_areas(ld.set.hydraulics, &a_cap, &a_ann);
            for (k = 0; k < 3; k++) {
                double fk = out[RPS3_OUT_FORCE + k], ldk = out[RPS3_OUT_LEG_RATE + k];
                double dfk = d[RPS3_OUT_FORCE + k], dldk = d[RPS3_OUT_LEG_RATE + k];
                double dp = (fk >= 0.0 ? 1.0 / a_cap : -1.0 / a_ann) * dfk;
                d[RPS3_SLOT_HYDRAULICS + RPS3_HYD_PRESSURE + k] = dp;
                d[RPS3_SLOT_HYDRAULICS + RPS3_HYD_SIDE + k] = 0.0;
                d[RPS3_SLOT_HYDRAULICS + RPS3_HYD_FLOW + k] = (ldk >= 0.0 ? a_cap : -a_ann) * dldk;
                d[RPS3_SLOT_HYDRAULICS + RPS3_HYD_POWER + k] = dfk * ldk + fk * dldk;
                d[RPS3_SLOT_HYDRAULICS + RPS3_HYD_MARGIN + k] = ld.set.has_supply ? -dp : 0.0;
            }
        }
        /* traj_* is the motion input itself. */
        for (k = 0; k < N_STATE; k++) {
            d[RPS3_SLOT_MOTION + k] = ds[k];
        }
    } else {
        forward_state(inst, x);
        forces(inst, f);
        rps3_kernel_forward_tangent(ld.set.model, x, x + 3, f, dx, dx + 3, df, dw, tangent);
        /* The states (and der(z) .. der(gammad), the same slots) and qdd. */
        for (k = 0; k < N_X; k++) {
            d[RPS3_SLOT_MOTION + k] = dx[k];
        }
        for (k = 0; k < 3; k++) {
            d[RPS3_SLOT_MOTION + 6 + k] = tangent[k];
            d[RPS3_OUT_LEG_LEN + k] = tangent[3 + k];
            d[RPS3_OUT_LEG_RATE + k] = tangent[6 + k];
        }
        d[RPS3_OUT_X] = tangent[9];
        d[RPS3_OUT_Y] = tangent[10];
        d[RPS3_OUT_DET_JA] = tangent[11];
    }
    for (i = 0; i < n_unknown; i++) {
        const rps3_var *v = rps3_var_of(inst, unknown[i]);
        if (!isfinite(d[v->index])) {
            sb_init(&b, msg, size);
            sb_printf(&b, "%s: at t = ", F);
            sb_display(&b, t);
            sb_printf(&b, " s the derivative of %s is not finite; the state is out of range",
                      v->name);
            return RPS3_DISCARD;
        }
    }
    for (i = 0; i < n_unknown; i++) {
        dv_unknown[i] = d[rps3_var_of(inst, unknown[i])->index];
    }
    return RPS3_OK;
}
