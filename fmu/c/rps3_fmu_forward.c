/* The forward FMU of the rpsgen C FMU runtime (rps3_forward_model): the holding forces, the
 * RK4 integrator with its sub-step grid and the checks of every stage, its part of
 * fmi2DoStep, the continuous states and derivatives of Model Exchange, and its directional
 * derivative by one call of rps3_kernel_forward_tangent. A port of the forward parts of
 * fmu/src/instance.rs, fmu/src/model.rs and fmu/src/derivatives.rs; what both models share
 * is in rps3_fmu_model.c.
 *
 * Part of the rpsgen C FMU runtime (fmu/c/, see rps3_fmu.h and rps3_fmu_models.h). Strict
 * C99, no globals, no allocation other than through the importer's callbacks. */

#include <math.h>
#include <string.h>

#include "rps3_fmu_models.h"

static const char *const FORCE_NAMES[3] = {"F1", "F2", "F3"};

/* ---- the forward dynamics ----------------------------------------------------------------- */

/* rps3_generated::forward_dynamics: qdd of the forces. */
static int eval_accel(const rps3_params *p, const double q[3], const double qd[3],
                      const double force[3], double qdd[3], char *err, size_t size)
{
    double o[RPS3_KERNEL_FORWARD_OUT_LEN];
    rps3_kernel_forward_prepared(p->set.model, p->pre_forward, q, qd, force, o);
    if (rps3_check_finite(force, FORCE_NAMES, 3, err, size) ||
        rps3_check_finite(q, rps3_state_names, 3, err, size) ||
        rps3_check_finite(qd, rps3_state_names + 3, 3, err, size)) {
        return 1;
    }
    /* out: qdd[0..3], M[3..12], h[12..15], L[15..18], det JA [18], det M [19]. */
    if (rps3_check_pose(p, q, o[18], o + 15, err, size) ||
        rps3_check_output(o + 3, NULL, "M", 9, err, size) ||
        rps3_check_output(o + 12, NULL, "h", 3, err, size) || rps3_check_det_m(o[19], err, size) ||
        rps3_check_output(o, rps3_state_names + 6, NULL, 3, err, size)) {
        return 1;
    }
    qdd[0] = o[0];
    qdd[1] = o[1];
    qdd[2] = o[2];
    return 0;
}

/* model::check_state: (q, qd) evaluated at rest. */
static int check_state(const rps3_params *p, const double x[RPS3_N_X],
                       double out[RPS3_N_INVERSE_OUT], char *err, size_t size)
{
    double s[RPS3_N_STATE] = {0};
    int i;
    for (i = 0; i < RPS3_N_X; i++) {
        s[i] = x[i];
    }
    return rps3_eval_inverse(p, s, out, err, size);
}

static void forces(const rps3_instance *inst, double f[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        f[k] = rps3_role_value(inst, RPS3_ROLE_FORCE, k);
    }
}

/* ---- states and outputs ------------------------------------------------------------------ */

/* Instance::start_state. */
static void forward_start_state(const rps3_instance *inst, double x[RPS3_N_X])
{
    int i;
    for (i = 0; i < RPS3_N_X; i++) {
        x[i] = rps3_role_value(inst, RPS3_ROLE_START_STATE, i);
    }
}

/* Instance::forward_state: the start parameters until initialization ends. */
static void forward_state(const rps3_instance *inst, double x[RPS3_N_X])
{
    if (inst->mode == RPS3_MODE_INSTANTIATED || inst->mode == RPS3_MODE_INITIALIZATION) {
        forward_start_state(inst, x);
    } else {
        memcpy(x, inst->data.x, sizeof inst->data.x);
    }
}

/* instance.rs `kinematic`: the design outputs of a state's kinematics. */
static void kinematic(const double inv[RPS3_N_INVERSE_OUT], double design[RPS3_N_DESIGN_OUT])
{
    int i;
    for (i = 0; i < RPS3_N_DESIGN_OUT; i++) {
        design[i] = i < RPS3_N_INVERSE_OUT ? inv[i] : 0.0;
    }
}

/* model::holding_forces at the default start state (the home pose at rest). */
static void forward_holding_forces(const rps3_params *p, const double home[RPS3_N_STATE],
                                   double hold[3])
{
    double inv[RPS3_N_INVERSE_OUT];
    char err[RPS3_MSG_MAX];
    int i;
    if (rps3_eval_inverse(p, home, inv, err, sizeof err) == 0) {
        for (i = 0; i < 3; i++) {
            hold[i] = inv[RPS3_OUT_FORCE + i];
        }
    }
}

static int forward_home_design(const rps3_params *p, const double s[RPS3_N_STATE],
                               double design[RPS3_N_DESIGN_OUT], char *err, size_t size)
{
    double inv[RPS3_N_INVERSE_OUT];
    if (rps3_eval_inverse(p, s, inv, err, size)) {
        return 1;
    }
    kinematic(inv, design);
    return 0;
}

/* Instance::outputs_at of the forward FMU: the kinematics of its state and its accelerations
 * under the forces at time t. */
static int forward_outputs_at(const rps3_instance *inst, const rps3_params *p,
                              const rps3_params *ld, double t, double out[RPS3_N_OUTPUT_SLOTS],
                              char *err, size_t size)
{
    char why[RPS3_MSG_MAX];
    double design[RPS3_N_DESIGN_OUT];
    rps3_sbuf b;
    double x[RPS3_N_X], f[3], inv[RPS3_N_INVERSE_OUT], s[RPS3_N_STATE];
    forward_state(inst, x);
    forces(inst, f);
    if (check_state(p, x, inv, why, sizeof why)) {
        rps3_sb_init(&b, err, size);
        rps3_sb_puts(&b, "at t = ");
        rps3_sb_display(&b, t);
        rps3_sb_puts(&b, " s the state (z, beta, gamma, zd, betad, gammad) = ");
        rps3_sb_debug_array(&b, x, RPS3_N_X);
        rps3_sb_puts(&b, " is refused: ");
        rps3_sb_puts(&b, why);
        return 1;
    }
    memcpy(s, x, sizeof x);
    if (eval_accel(ld, x, x + 3, f, s + 6, why, sizeof why)) {
        double u[6];
        rps3_wrench(inst, u);
        rps3_sb_init(&b, err, size);
        rps3_sb_puts(&b, "at t = ");
        rps3_sb_display(&b, t);
        rps3_sb_puts(&b, " s the forward dynamics at (q, qd) = ");
        rps3_sb_debug_array(&b, x, RPS3_N_X);
        rps3_sb_puts(&b, ", F = ");
        rps3_sb_debug_array(&b, f, 3);
        rps3_sb_puts(&b, ", external wrench ");
        rps3_sb_debug_array(&b, u, 6);
        rps3_sb_puts(&b, " cannot be evaluated: ");
        rps3_sb_puts(&b, why);
        return 1;
    }
    kinematic(inv, design);
    return rps3_make_slots(inst, s, design, t, out, err, size);
}

/* The start state must be one the model accepts. */
static rps3_result forward_exit_initialization(rps3_instance *inst, const rps3_params *p,
                                               const double x[RPS3_N_X], char *msg, size_t size)
{
    double inv[RPS3_N_INVERSE_OUT];
    char why[RPS3_MSG_MAX];
    rps3_sbuf b;
    (void)inst;
    if (check_state(p, x, inv, why, sizeof why)) {
        rps3_sb_init(&b, msg, size);
        rps3_sb_puts(&b, "the start state (z_start .. gammad_start) = ");
        rps3_sb_debug_array(&b, x, RPS3_N_X);
        rps3_sb_puts(&b, " is refused: ");
        rps3_sb_puts(&b, why);
        return RPS3_ERROR;
    }
    return RPS3_OK;
}

static int forward_motion_from_inputs(const rps3_instance *inst)
{
    (void)inst;
    return 0;
}

static rps3_result forward_set_input_derivatives(rps3_instance *inst,
                                                 const fmi2ValueReference *vr, size_t n,
                                                 const fmi2Integer *order, const double *values,
                                                 char *msg, size_t size)
{
    static const char *const F = "fmi2SetRealInputDerivatives";
    size_t i;
    rps3_sbuf b;
    for (i = 0; i < n; i++) {
        const rps3_var *v = rps3_typed(inst, vr[i], RPS3_REAL, F, msg, size);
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
            rps3_sb_init(&b, msg, size);
            rps3_sb_printf(&b, "%s: derivative of order %d of %s = ", F, (int)order[i], v->name);
            rps3_sb_display(&b, values[i]);
            rps3_sb_puts(&b, ": expected a finite number");
            return RPS3_ERROR;
        }
    }
    for (i = 0; i < n; i++) {
        const rps3_var *v = rps3_var_of(inst, vr[i]);
        inst->data.input_derivs[order[i] - 1][v->index] = values[i];
    }
    return RPS3_OK;
}

/* ---- RK4 -------------------------------------------------------------------------------- */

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
    double x[RPS3_N_X];
    char error[RPS3_MSG_MAX];
} step_error;

/* model.rs `rhs` at one stage; nonzero with e filled when refused. */
static int rk4_stage(const rps3_params *p, const force_signal *sig, int stage, double ts,
                     const double xs[RPS3_N_X], double k[RPS3_N_X], step_error *e)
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

static void axpy(const double x[RPS3_N_X], double a, const double k[RPS3_N_X], double out[RPS3_N_X])
{
    int i;
    for (i = 0; i < RPS3_N_X; i++) {
        out[i] = x[i] + a * k[i];
    }
}

/* model::rk4: classical RK4 from t0 to t0 + h in sub-steps of at most max_step on the grid
 * t0 + k max_step, the last one shortened to land on t0 + h (a remainder below 1e-9
 * max_step merged into the previous sub-step); every stage state and the end state checked. */
static int rk4(const rps3_params *p, const double x0[RPS3_N_X], double t0, double h,
               double max_step, const force_signal *sig, double x_out[RPS3_N_X], step_error *e)
{
    double t_end = t0 + h;
    double n_full = floor(h / max_step * (1.0 + 1e-12));
    double rem = h - n_full * max_step;
    double n = (rem > 1e-9 * max_step || n_full == 0.0) ? n_full + 1.0 : n_full;
    double x[RPS3_N_X], t = t0, kk;
    double inv[RPS3_N_INVERSE_OUT];
    memcpy(x, x0, sizeof x);
    for (kk = 1.0; kk <= n; kk += 1.0) {
        double t_next = kk == n ? t_end : t0 + kk * max_step;
        double dt = t_next - t;
        double k1[RPS3_N_X], k2[RPS3_N_X], k3[RPS3_N_X], k4[RPS3_N_X], xs[RPS3_N_X];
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
        for (i = 0; i < RPS3_N_X; i++) {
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

/* The RK4 sub-steps from tc to tc + h with the forces (and their derivatives) as set. */
static rps3_result forward_do_step(rps3_instance *inst, const rps3_params *p, double tc,
                                   double h, char *msg, size_t size)
{
    double t = inst->data.time;
    char why[RPS3_MSG_MAX];
    rps3_sbuf b;
    double max_step = rps3_role_value(inst, RPS3_ROLE_INTEGRATOR_STEP, 0);
    double sub_steps = ceil(h / max_step);
    force_signal sig;
    rps3_params ld;
    step_error e;
    double x[RPS3_N_X];
    /* A step of more sub-steps than this would hang the host; such a ratio is a mistake
     * in the settings, named in the error. */
    if (!(sub_steps <= RPS3_MAX_SUB_STEPS)) {
        rps3_sb_init(&b, msg, size);
        rps3_sb_puts(&b, "fmi2DoStep: communicationStepSize = ");
        rps3_sb_display(&b, h);
        rps3_sb_puts(&b, " s with integrator_step = ");
        rps3_sb_exp(&b, max_step);
        rps3_sb_puts(&b, " s needs ");
        rps3_sb_exp(&b, sub_steps);
        rps3_sb_puts(&b, " RK4 sub-steps: at most ");
        rps3_sb_exp(&b, RPS3_MAX_SUB_STEPS);
        rps3_sb_puts(&b, "; raise integrator_step or shorten the step");
        return RPS3_ERROR;
    }
    sig.t0 = tc;
    forces(inst, sig.value);
    memcpy(sig.derivs, inst->data.input_derivs, sizeof sig.derivs);
    if (rps3_loaded(inst, p, &ld, why, sizeof why)) {
        rps3_step_discarded(msg, size, tc, h, t, why);
        return RPS3_DISCARD;
    }
    if (rk4(&ld, inst->data.x, tc, h, max_step, &sig, x, &e)) {
        rps3_sb_init(&b, why, sizeof why);
        rps3_sb_puts(&b, "at t = ");
        rps3_sb_display(&b, e.t);
        if (e.stage == 5) {
            rps3_sb_puts(&b, " s (the state the step ends in)");
        } else {
            rps3_sb_printf(&b, " s (RK4 stage %d)", e.stage);
        }
        rps3_sb_puts(&b, " the state (z, beta, gamma, zd, betad, gammad) = ");
        rps3_sb_debug_array(&b, e.x, RPS3_N_X);
        rps3_sb_puts(&b, " is refused: ");
        rps3_sb_puts(&b, e.error);
        rps3_step_discarded(msg, size, tc, h, t, why);
        return RPS3_DISCARD;
    }
    memcpy(inst->data.x, x, sizeof x);
    memset(inst->data.input_derivs, 0, sizeof inst->data.input_derivs);
    return RPS3_OK;
}

/* ---- Model Exchange ---------------------------------------------------------------------- */

static rps3_result check_nx(const rps3_instance *inst, size_t nx, const char *func, char *msg,
                            size_t size)
{
    size_t n = rps3_n_states(inst);
    if (nx != n) {
        rps3_msg(msg, size, "%s: nx = %lu: %s has %lu continuous states%s", func,
                 (unsigned long)nx, rps3_model_id(inst), (unsigned long)n,
                 n > 0 ? " (z, beta, gamma, zd, betad, gammad)" : "");
        return RPS3_ERROR;
    }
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
    double s[RPS3_N_X];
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
    if (rps3_checked_params(inst, &p, msg, size) != RPS3_OK) {
        return RPS3_ERROR;
    }
    if (rps3_outputs_at(inst, &p, inst->data.time, out, why, sizeof why)) {
        rps3_msg(msg, size, "fmi2GetDerivatives: %s", why);
        return RPS3_DISCARD;
    }
    for (i = 0; i < nx; i++) {
        dx[i] = out[RPS3_SLOT_MOTION + 3 + i];
    }
    return RPS3_OK;
}

/* ---- directional derivatives ----------------------------------------------------------- */

/* The derivatives along (dq, dqd, dF, dw) by rps3_kernel_forward_tangent. */
static void forward_tangent(const rps3_instance *inst, const rps3_params *ld, double t,
                            const double out[RPS3_N_OUTPUT_SLOTS], rps3_seed *seed,
                            double d[RPS3_N_OUTPUT_SLOTS])
{
    double x[RPS3_N_X], f[3], tangent[RPS3_KERNEL_FORWARD_TANGENT_OUT_LEN];
    int k;
    (void)t;
    (void)out;
    forward_state(inst, x);
    forces(inst, f);
    rps3_kernel_forward_tangent(ld->set.model, x, x + 3, f, seed->dx, seed->dx + 3, seed->df,
                                seed->dw, tangent);
    /* The states (and der(z) .. der(gammad), the same slots) and qdd. */
    for (k = 0; k < RPS3_N_X; k++) {
        d[RPS3_SLOT_MOTION + k] = seed->dx[k];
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

const rps3_model_ops rps3_forward_model = {
    RPS3_N_X,
    forward_start_state,
    forward_holding_forces,
    forward_home_design,
    forward_outputs_at,
    forward_exit_initialization,
    forward_motion_from_inputs,
    forward_set_input_derivatives,
    forward_do_step,
    forward_tangent,
};
