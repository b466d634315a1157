/* What the three model files of the rpsgen C FMU runtime share (fmu/c/, see rps3_fmu.h):
 *
 *   rps3_fmu_model.c    what both models share, and the dispatch by kind
 *   rps3_fmu_inverse.c  the inverse FMU (rps3_inverse_model)
 *   rps3_fmu_forward.c  the forward FMU (rps3_forward_model)
 *
 * Internal to those three files: rps3_fmi2.c, rps3_fmu_params.c and rps3_fmu_motion.c see
 * only rps3_fmu.h. */
#ifndef RPS3_FMU_MODELS_H
#define RPS3_FMU_MODELS_H

#include <stddef.h>

#include "rps3_fmu.h"

#if defined(__GNUC__)
#define RPS3_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define RPS3_PRINTF(f, a)
#endif

/* The number of values of State::to_array (q, qd, qdd) and of the forward FMU's continuous
 * states (q, qd). */
enum { RPS3_N_STATE = 9, RPS3_N_X = 6 };
/* rps3_model::STATE_NAMES: z .. gammadd. */
extern const char *const rps3_state_names[RPS3_N_STATE];

/* ---- messages: a bounded string builder and Rust's float formatting ------------------- */

typedef struct {
    char *buf;
    size_t size;
    size_t len;
} rps3_sbuf;

void rps3_sb_init(rps3_sbuf *b, char *buf, size_t size);
void rps3_sb_puts(rps3_sbuf *b, const char *s);
void rps3_sb_printf(rps3_sbuf *b, const char *fmt, ...) RPS3_PRINTF(2, 3);
/* Rust's `{}`, `{:e}` and `{:?}` of an f64, and `{:?}` of an [f64; n]. */
void rps3_sb_display(rps3_sbuf *b, double x);
void rps3_sb_exp(rps3_sbuf *b, double x);
void rps3_sb_debug(rps3_sbuf *b, double x);
void rps3_sb_debug_array(rps3_sbuf *b, const double *x, size_t n);

/* ---- the instance's variables -------------------------------------------------------- */

/* The value of a role (Instance::value); 0 when this kind has no such variable. */
double rps3_role_value(const rps3_instance *inst, int role, int index);
/* The name of the variable of a role, or "?". */
const char *rps3_role_name(const rps3_instance *inst, int role, int index);
/* The model identifier of the instance's kind. */
const char *rps3_model_id(const rps3_instance *inst);
/* Instance::typed: the variable of vr if it has the type, else NULL with the message. */
const rps3_var *rps3_typed(const rps3_instance *inst, fmi2ValueReference vr, int type,
                           const char *func, char *msg, size_t size);
/* The external-wrench inputs. */
void rps3_wrench(const rps3_instance *inst, double u[6]);

/* ---- the checks after each kernel (rps3-generated's safe API, EvalError's messages) ---- */

/* "non-finite input: {name} = {value}". */
int rps3_check_finite(const double *x, const char *const *names, size_t n, char *err,
                      size_t size);
/* "the result is not finite ({name} = {value}); ..."; names NULL: every value is `name`. */
int rps3_check_output(const double *x, const char *const *names, const char *name, size_t n,
                      char *err, size_t size);
/* The workspace, then positive leg lengths, then |det JA| >= DET_JA_MIN. */
int rps3_check_pose(const rps3_params *p, const double q[3], double det_ja,
                    const double leg_len[3], char *err, size_t size);
int rps3_check_det_m(double det_m, char *err, size_t size);
/* rps3_generated::check_inverse, and inverse_dynamics (the kernel, then that check). */
int rps3_check_inverse(const rps3_params *p, const double s[RPS3_N_STATE],
                       const double out[RPS3_N_INVERSE_OUT], char *err, size_t size);
int rps3_eval_inverse(const rps3_params *p, const double s[RPS3_N_STATE],
                      double out[RPS3_N_INVERSE_OUT], char *err, size_t size);

/* ---- parameters, outputs, steps ------------------------------------------------------ */

/* The validated parameters and the instance's own checks (Instance::outputs). */
rps3_result rps3_checked_params(rps3_instance *inst, rps3_params *p, char *msg, size_t size);
/* Instance::loaded: the parameters with the external-wrench inputs added; nonzero (the
 * reason in err) when that is refused. */
int rps3_loaded(const rps3_instance *inst, const rps3_params *p, rps3_params *out, char *err,
                size_t size);
/* instance.rs `slots`: the output slots of a state and its design outputs. */
int rps3_make_slots(const rps3_instance *inst, const double s[RPS3_N_STATE],
                    const double design[RPS3_N_DESIGN_OUT], double t,
                    double out[RPS3_N_OUTPUT_SLOTS], char *err, size_t size);
/* Instance::outputs_at: the outputs at time t; nonzero (the reason in err) when refused. */
int rps3_outputs_at(const rps3_instance *inst, const rps3_params *p, double t,
                    double out[RPS3_N_OUTPUT_SLOTS], char *err, size_t size);
/* The message of a discarded fmi2DoStep. */
void rps3_step_discarded(char *msg, size_t size, double tc, double h, double t,
                         const char *why);

/* ---- the models ---------------------------------------------------------------------- */

/* The direction of fmi2GetDirectionalDerivative, by kind of known. */
typedef struct {
    double ds[RPS3_N_STATE]; /* motion inputs (inverse FMU) */
    double dx[RPS3_N_X];     /* continuous states (forward FMU, Model Exchange) */
    double df[3];            /* forces (forward FMU) */
    double dw[6];            /* external wrench (both) */
} rps3_seed;

/* What differs between the two FMUs; rps3_fmu_model.c calls them by inst->kind. */
typedef struct {
    size_t n_states; /* continuous states (Model Exchange) */
    /* Instance::start_state. */
    void (*start_state)(const rps3_instance *inst, double x[RPS3_N_X]);
    /* The start values of role-START_HOLD variables at the home pose at rest (NaN if
     * refused or none). */
    void (*holding_forces)(const rps3_params *p, const double home[RPS3_N_STATE],
                           double hold[3]);
    /* The design outputs at the home pose at rest; nonzero when refused. */
    int (*home_design)(const rps3_params *p, const double s[RPS3_N_STATE],
                       double design[RPS3_N_DESIGN_OUT], char *err, size_t size);
    /* The outputs at time t: p the parameters, ld with the wrench inputs added. */
    int (*outputs_at)(const rps3_instance *inst, const rps3_params *p, const rps3_params *ld,
                      double t, double out[RPS3_N_OUTPUT_SLOTS], char *err, size_t size);
    /* The kind's part of fmi2ExitInitializationMode, with the start state x. */
    rps3_result (*exit_initialization)(rps3_instance *inst, const rps3_params *p,
                                       const double x[RPS3_N_X], char *msg, size_t size);
    /* Whether the motion comes from the inputs (outputs refused at the start are then the
     * home outputs, not an error). */
    int (*motion_from_inputs)(const rps3_instance *inst);
    rps3_result (*set_input_derivatives)(rps3_instance *inst, const fmi2ValueReference *vr,
                                         size_t n, const fmi2Integer *order,
                                         const double *values, char *msg, size_t size);
    /* The kind's part of fmi2DoStep, after the shared checks of its arguments. */
    rps3_result (*do_step)(rps3_instance *inst, const rps3_params *p, double tc, double h,
                           char *msg, size_t size);
    /* The derivative d of every output slot along seed (may be changed), at time t, with the
     * outputs out there (already evaluated and checked). */
    void (*tangent)(const rps3_instance *inst, const rps3_params *ld, double t,
                    const double out[RPS3_N_OUTPUT_SLOTS], rps3_seed *seed,
                    double d[RPS3_N_OUTPUT_SLOTS]);
} rps3_model_ops;

extern const rps3_model_ops rps3_inverse_model, rps3_forward_model;

#endif
