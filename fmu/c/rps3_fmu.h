/* The internal interface of the rpsgen C FMU runtime (fmu/c/): the instance, and what each
 * file offers the others. Not installed; the shared library exports only the fmi2* functions.
 *
 *   rps3_fmi2.c        the 44 fmi2* entry points: argument and pointer checks, the state
 *                      machine (generated table), logging, instances and FMU states
 *                      (get/set/serialize with a version and a checksum)
 *   rps3_fmu_model.c   what both models share: values by role, set/get, parameters and
 *                      their validation, the checks after each kernel, output slots,
 *                      initialization, reset, the directional-derivative arguments, and
 *                      the dispatch by kind (ports of fmu/src/instance.rs, model.rs,
 *                      derivatives.rs; the three model files share rps3_fmu_models.h)
 *   rps3_fmu_inverse.c the inverse FMU: motion sources, design outputs and hydraulic
 *                      quantities, its step, its directional derivative
 *   rps3_fmu_forward.c the forward FMU: holding forces, RK4, its step, Model Exchange
 *                      states and derivatives, its directional derivative
 *   rps3_fmu_params.c  the resources folder (file: URIs, resources/params.txt,
 *                      resources/model.txt), parameter validation (rps3-model's rules) and
 *                      the workspace check with its messages (MODEL.md section 14)
 *   rps3_fmu_motion.c  motion files (the TOML waypoint files of rps3_model::motion)
 *   generated/c/rps3_fmu_tables.c, rps3_kernels.c   generated from the Rust tables and the
 *                      symbolic model
 *
 * Conventions: no globals (the tables are const), memory only through the importer's
 * callbacks (rps3_alloc / rps3_free), strict C99. Functions that can fail return an
 * rps3_result and write their message into the `msg` buffer they are given (always
 * NUL-terminated, truncated to its size). */
#ifndef RPS3_FMU_H
#define RPS3_FMU_H

#include <stddef.h>

#include "rps3_fmi2.h"
#include "rps3_fmu_tables.h"
#include "rps3_kernels.h"

typedef enum {
    RPS3_OK = 0,
    RPS3_DISCARD = 1, /* a refused state: the instance is unchanged and usable (fmi2Discard) */
    RPS3_ERROR = 2    /* bad arguments, invalid parameters, ... (fmi2Error) */
} rps3_result;

enum { RPS3_CS = 0, RPS3_ME = 1 };

#define RPS3_MSG_MAX 8192

/* Memory through the importer's callbacks (calloc semantics: zeroed). */
void *rps3_alloc(const fmi2CallbackFunctions *cb, size_t n, size_t size);
void rps3_free(const fmi2CallbackFunctions *cb, void *p);
/* A copy of `s` (NULL for NULL), allocated with the callbacks. */
char *rps3_strdup(const fmi2CallbackFunctions *cb, const char *s);
/* snprintf into msg[RPS3_MSG_MAX]-sized buffers; appends with rps3_msg_append. */
void rps3_msg(char *msg, size_t size, const char *fmt, ...);
void rps3_msg_append(char *msg, size_t size, const char *fmt, ...);

/* ---- rps3_fmu_params.c ---------------------------------------------------------------- */

/* A parameter set as the FMU variables hold it: the 45 flat model parameters, the 12
 * limits, and the [hydraulics] table (has_hydraulics; has_supply for the supply pressure). */
typedef struct {
    double model[RPS3_N_PARAMS];
    double limits[RPS3_N_LIMITS];
    double hydraulics[RPS3_N_HYDRAULIC_PARAMS];
    int has_hydraulics;
    int has_supply;
} rps3_param_set;

/* A validated parameter set with what every evaluation needs: det JA at the home pose, and
 * the prepared arrays of the parameter-hoisted kernels (rps3_kernel_<name>_prepare of
 * set.model; rps3_prepare_kernels fills them). */
typedef struct {
    rps3_param_set set;
    double det_ja_home;
    double pre_inverse[RPS3_KERNEL_INVERSE_PREPARE_PRE_LEN];
    double pre_forward[RPS3_KERNEL_FORWARD_PREPARE_PRE_LEN];
    double pre_design[RPS3_KERNEL_DESIGN_PREPARE_PRE_LEN];
} rps3_params;

/* Fills the prepared arrays of `p` from p->set.model (after validation, and after a change of
 * the model parameters such as rps3_loaded's). */
void rps3_prepare_kernels(rps3_params *p);

/* What fmi2Instantiate learns from the resources folder. */
typedef struct {
    rps3_param_set params;   /* resources/params.txt, or the embedded paper robot */
    int has_record;          /* resources/model.txt was there: */
    int kind;                /*   its model (RPS3_KIND_*) */
    char guid[128];          /*   and its GUID */
    char *dir;               /* the resources folder (callback-allocated), or NULL */
    char source[1024];       /* where the parameters came from, for messages */
} rps3_resources;

/* The paper robot (MODEL.md section 9) with its limits, no hydraulics. */
void rps3_paper_params(rps3_param_set *out);
/* Reads the resource location (a file: URI, or NULL / "" for none). */
rps3_result rps3_resources_load(const fmi2CallbackFunctions *cb, const char *location,
                                rps3_resources *out, char *msg, size_t size);
void rps3_resources_free(const fmi2CallbackFunctions *cb, rps3_resources *res);
/* Validation with rps3-model's rules (model/src/validate.rs, limits.rs): every problem at
 * once, "invalid parameters: <key> = <value>: expected <what>; ..." as the Rust runtime. */
rps3_result rps3_fmu_params_validate(const rps3_param_set *in, rps3_params *out, char *msg,
                                 size_t size);
/* The workspace check of MODEL.md section 14 (rps3_model::Workspace::check): RPS3_OK, or
 * RPS3_DISCARD with the limit, the value and the bound in msg (as WorkspaceError's Display). */
rps3_result rps3_workspace_check(const rps3_params *p, const double q[3],
                                 const double leg_len[3], double det_ja, char *msg,
                                 size_t size);
/* Leg lengths and det JA at a pose (rps3_model::home_pose). */
void rps3_pose_kinematics(const double model[RPS3_N_PARAMS], const double q[3],
                          double leg_len[3], double *det_ja);

/* ---- rps3_fmu_motion.c ---------------------------------------------------------------- */

/* A motion file (rps3_model::motion::Motion) with the path it was read from and its text
 * (an FMU state carries both and re-parses the text on restore). */
typedef struct rps3_motion rps3_motion;
/* Parses `text`; errors name `name` (and the line, key, value) like Motion::parse. */
rps3_motion *rps3_motion_parse(const fmi2CallbackFunctions *cb, const char *path,
                               const char *text, char *msg, size_t size);
/* Reads the file `name` (in the resources folder `dir`, or absolute) and checks every
 * waypoint against the workspace of `p` (LoadedMotion::load). */
rps3_motion *rps3_motion_load(const fmi2CallbackFunctions *cb, const char *dir,
                              const char *name, const rps3_params *p, char *msg, size_t size);
const char *rps3_motion_path(const rps3_motion *m);
const char *rps3_motion_text(const rps3_motion *m);
/* The state (q, qd, qdd as State::to_array) at time t. */
void rps3_motion_state(const rps3_motion *m, double t, double s[9]);
void rps3_motion_free(const fmi2CallbackFunctions *cb, rps3_motion *m);

/* ---- the instance (rps3_fmi2.c owns its life, the model files its values) --------------- */

/* Everything fmi2GetFMUstate saves and fmi2Reset restores (ModelData of instance.rs). */
typedef struct {
    double time, start_time, stop_time;
    int stop_defined;
    double values[RPS3_VR_LIMIT];           /* by value reference; outputs unused */
    double x[6];                            /* forward FMU: (q, qd) at `time` */
    double input_derivs[2][3];              /* forward FMU: F1..F3 orders 1, 2 */
    double last_outputs[RPS3_N_OUTPUT_SLOTS];
    char *motion_file;                      /* callback-allocated; NULL = "" */
    rps3_motion *motion;                    /* read when initialization ended, or NULL */
} rps3_data;

/* The roles of rps3_fmu_tables.h and a bound on their indices (the output slots are the
 * largest). */
#define RPS3_N_ROLES (RPS3_ROLE_OUTPUT + 1)
#define RPS3_ROLE_INDEX_LIMIT RPS3_N_OUTPUT_SLOTS

#define RPS3_INSTANCE_MAGIC 0x52505333494e5354ULL /* "RPS3INST" */

typedef struct {
    unsigned long long magic;
    int kind;                               /* RPS3_KIND_* */
    int interface;                          /* RPS3_CS, RPS3_ME */
    int mode;                               /* RPS3_MODE_* */
    const rps3_var *vars;                   /* the kind's table */
    size_t n_vars;
    /* by value reference: the index into vars + 1 of a variable this robot has, else 0 */
    unsigned short var_of_vr[RPS3_VR_LIMIT];
    /* by role and index: the index into vars + 1 of the first present variable, else 0 */
    unsigned short var_of_role[RPS3_N_ROLES][RPS3_ROLE_INDEX_LIMIT];
    /* The last parameter set that validated, and its validation: validation is a pure
     * function of the set, so a set equal to it byte for byte needs none again (the
     * parameters are fixed after initialization; an FMU state or fmi2Reset may bring back
     * other values, which the comparison sees). */
    int validated_ok;
    rps3_param_set validated_set;
    rps3_params validated;
    unsigned char shown[RPS3_N_OUTPUT_SLOTS]; /* slots some present variable shows */
    rps3_param_set resource_params;         /* the archive's parameter set (has_* decide presence) */
    rps3_data data;
    rps3_data initial;                      /* right after instantiation, for fmi2Reset */
    char *resources_dir;                    /* NULL if the importer gave none */
    char *name;
    fmi2CallbackFunctions cb;
    int logging_on;
    unsigned char log_enabled[RPS3_N_LOG_CATEGORIES];
    char msg[RPS3_MSG_MAX];                 /* the message of the last failing call */
} rps3_instance;

/* ---- the models: rps3_fmu_model.c, rps3_fmu_inverse.c, rps3_fmu_forward.c ---------------- */

/* The variable of a value reference this instance has, or NULL. */
const rps3_var *rps3_var_of(const rps3_instance *inst, fmi2ValueReference vr);
/* Fills inst->var_of_vr, shown, data (start values, last_outputs at home), initial.
 * inst->kind, vars, n_vars, resource_params and cb are set by the caller. */
rps3_result rps3_model_instantiate(rps3_instance *inst, char *msg, size_t size);
/* fmi2Reset: data = initial (deep copy of the strings and the motion). */
rps3_result rps3_model_reset(rps3_instance *inst, char *msg, size_t size);
/* Deep copy and release of rps3_data (motion_file, motion), for reset and FMU states. */
rps3_result rps3_data_copy(const fmi2CallbackFunctions *cb, rps3_data *dst,
                           const rps3_data *src, char *msg, size_t size);
void rps3_data_release(const fmi2CallbackFunctions *cb, rps3_data *d);

/* type: RPS3_REAL or RPS3_INTEGER (Integer values travel as exact doubles). `func` is the
 * entry point's name for messages. A refused call changes nothing. */
rps3_result rps3_set_values(rps3_instance *inst, const fmi2ValueReference *vr, size_t n,
                            const double *values, int type, const char *func, char *msg,
                            size_t size);
rps3_result rps3_get_values(rps3_instance *inst, const fmi2ValueReference *vr, size_t n,
                            double *values, int type, const char *func, char *msg, size_t size);
rps3_result rps3_set_strings(rps3_instance *inst, const fmi2ValueReference *vr, size_t n,
                             const fmi2String *values, const char *func, char *msg,
                             size_t size);
/* The strings stay valid until the next call on the instance. */
rps3_result rps3_get_strings(rps3_instance *inst, const fmi2ValueReference *vr, size_t n,
                             fmi2String *values, const char *func, char *msg, size_t size);

rps3_result rps3_setup_experiment(rps3_instance *inst, double start, int stop_defined,
                                  double stop, char *msg, size_t size);
/* Validation, the motion file, the start state; sets inst->mode to StepComplete (CS) or
 * EventMode (ME) on success. */
rps3_result rps3_exit_initialization(rps3_instance *inst, char *msg, size_t size);
rps3_result rps3_do_step(rps3_instance *inst, double tc, double h, char *msg, size_t size);
rps3_result rps3_set_input_derivatives(rps3_instance *inst, const fmi2ValueReference *vr,
                                       size_t n, const fmi2Integer *order,
                                       const double *values, char *msg, size_t size);
rps3_result rps3_directional_derivative(rps3_instance *inst, const fmi2ValueReference *unknown,
                                        size_t n_unknown, const fmi2ValueReference *known,
                                        size_t n_known, const double *dv_known,
                                        double *dv_unknown, char *msg, size_t size);

/* Model Exchange. */
size_t rps3_n_states(const rps3_instance *inst);
rps3_result rps3_set_time(rps3_instance *inst, double t, char *msg, size_t size);
rps3_result rps3_set_states(rps3_instance *inst, const double *x, size_t nx, char *msg,
                            size_t size);
rps3_result rps3_get_states(rps3_instance *inst, double *x, size_t nx, char *msg, size_t size);
rps3_result rps3_get_nominals(rps3_instance *inst, double *x, size_t nx, char *msg,
                              size_t size);
rps3_result rps3_get_event_indicators(rps3_instance *inst, size_t ni, char *msg, size_t size);
rps3_result rps3_get_derivatives(rps3_instance *inst, double *dx, size_t nx, char *msg,
                                 size_t size);
/* *terminate = 1 with the reason in msg when the accepted state is refused. */
rps3_result rps3_completed_integrator_step(rps3_instance *inst, int *terminate, char *msg,
                                           size_t size);


/* ---- added with rps3_fmu_params.c: shared helpers of rps3_fmu_params.c and
 * rps3_fmu_motion.c (numbers as Rust prints and reads them, files, paths) ------------- */

/* The resource files (fmu/src/resources.rs PARAMS_TXT_FILE, MODEL_FILE). */
#define RPS3_PARAMS_TXT_FILE "params.txt"
#define RPS3_MODEL_TXT_FILE "model.txt"

/* Rust's formatting of an f64: `{}` (DISPLAY), `{:?}` (DEBUG), `{:e}` (EXP), all with the
 * shortest digits that read back to the same double; NaN, inf, -inf. Returns buf. */
enum { RPS3_FMT_DISPLAY = 0, RPS3_FMT_DEBUG = 1, RPS3_FMT_EXP = 2 };
#define RPS3_F64_BUF 400
const char *rps3_fmt_f64(char buf[RPS3_F64_BUF], double v, int style);
/* Rust's `{:?}` of a string (quotes, escapes), truncated to size. Returns buf. */
const char *rps3_fmt_debug_str(char *buf, size_t size, const char *s);
/* The double nearest to (-1)^negative x digits[0..n] x 10^exp10 (digits: '0'..'9'),
 * independent of the locale. */
double rps3_decimal_to_f64(int negative, const char *digits, size_t n, long exp10);
/* s[0..n] as a number: [+-] digits [. digits] [(e|E) [+-] digits], inf, NaN or nan (the
 * forms Rust's `{:?}` prints); 0 if it is not one. Locale-independent. */
int rps3_parse_number(const char *s, size_t n, double *out);
/* Whether s[0..n] is valid UTF-8. */
int rps3_is_utf8(const char *s, size_t n);
/* The whole file, NUL-terminated, callback-allocated (length in *len); NULL with the errno
 * value in *err. rps3_io_error: its text as Rust's io::Error shows it ("... (os error N)"). */
char *rps3_read_file(const fmi2CallbackFunctions *cb, const char *path, size_t *len, int *err);
void rps3_io_error(char *buf, size_t size, int err);
/* resources.rs path_of_uri (callback-allocated), and dir/name. */
char *rps3_path_of_uri(const fmi2CallbackFunctions *cb, const char *uri, char *msg, size_t size);
char *rps3_path_join(const fmi2CallbackFunctions *cb, const char *dir, const char *name);
/* The text of resources/params.txt (fmu/src/resources.rs params_txt); `file` names it in
 * the messages ("<file>:<line>: unknown key ..."). Not validated. */
rps3_result rps3_params_txt_parse(const char *text, size_t len, const char *file,
                                  rps3_param_set *out, char *msg, size_t size);


/* ---- added with rps3_fmi2.c --------------------------------------------------------------- */

/* rps3_paper_guids: generated, in rps3_fmu_tables.h. */

#endif
