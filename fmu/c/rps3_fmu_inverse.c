/* The inverse FMU of the rpsgen C FMU runtime (rps3_inverse_model): its motion sources (the
 * paper trajectory, a motion file, the inputs), the design outputs with the hydraulic
 * quantities, its part of fmi2DoStep and its directional derivative by one call of
 * rps3_kernel_design_tangent. A port of the inverse parts of fmu/src/instance.rs and
 * fmu/src/derivatives.rs; what both models share is in rps3_fmu_model.c.
 *
 * Part of the rpsgen C FMU runtime (fmu/c/, see rps3_fmu.h and rps3_fmu_models.h). Strict
 * C99, no globals, no allocation other than through the importer's callbacks. */

#include <math.h>
#include <string.h>

#include "rps3_fmu_models.h"

static const double PI = 3.14159265358979323846;

/* ---- design outputs and hydraulic quantities ---------------------------------------------- */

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
static int eval_design(const rps3_params *p, const double s[RPS3_N_STATE],
                       double out[RPS3_N_DESIGN_OUT], char *err, size_t size)
{
    int i;
    rps3_kernel_design_prepared(p->set.model, p->pre_design, s, out);
    if (rps3_check_inverse(p, s, out, err, size)) {
        return 1;
    }
    if (rps3_check_output(out + RPS3_SLOT_REACTIONS, rps3_slot_names + RPS3_SLOT_REACTIONS, NULL,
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

/* ---- the motion ----------------------------------------------------------------------- */

static int trajectory_mode(const rps3_instance *inst)
{
    return rps3_role_value(inst, RPS3_ROLE_TRAJECTORY, 0) == 1.0;
}

/* rps3_model::PaperTrajectory::state. */
static void paper_state(double z0, double ab, double ag, double w, double t, double s[RPS3_N_STATE])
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
static void inverse_state(const rps3_instance *inst, double t, double s[RPS3_N_STATE])
{
    int i;
    if (trajectory_mode(inst)) {
        if (inst->data.motion != NULL) {
            rps3_motion_state(inst->data.motion, t, s);
            return;
        }
        paper_state(rps3_role_value(inst, RPS3_ROLE_PAPER, 0),
                    rps3_role_value(inst, RPS3_ROLE_PAPER, 1),
                    rps3_role_value(inst, RPS3_ROLE_PAPER, 2),
                    rps3_role_value(inst, RPS3_ROLE_PAPER, 3), t, s);
        return;
    }
    for (i = 0; i < RPS3_N_STATE; i++) {
        s[i] = rps3_role_value(inst, RPS3_ROLE_MOTION, i);
    }
}

/* ---- the model ------------------------------------------------------------------------ */

static void inverse_start_state(const rps3_instance *inst, double x[RPS3_N_X])
{
    int i;
    (void)inst;
    for (i = 0; i < RPS3_N_X; i++) {
        x[i] = 0.0;
    }
}

/* The inverse FMU has no holding-force inputs: hold stays as it is. */
static void inverse_holding_forces(const rps3_params *p, const double home[RPS3_N_STATE],
                                   double hold[3])
{
    (void)p;
    (void)home;
    (void)hold;
}

static int inverse_home_design(const rps3_params *p, const double s[RPS3_N_STATE],
                               double design[RPS3_N_DESIGN_OUT], char *err, size_t size)
{
    return eval_design(p, s, design, err, size);
}

/* Instance::outputs_at of the inverse FMU: the design outputs of its motion at time t. */
static int inverse_outputs_at(const rps3_instance *inst, const rps3_params *p,
                              const rps3_params *ld, double t, double out[RPS3_N_OUTPUT_SLOTS],
                              char *err, size_t size)
{
    char why[RPS3_MSG_MAX];
    double design[RPS3_N_DESIGN_OUT], s[RPS3_N_STATE];
    rps3_sbuf b;
    (void)p;
    inverse_state(inst, t, s);
    if (eval_design(ld, s, design, why, sizeof why)) {
        rps3_sb_init(&b, err, size);
        rps3_sb_puts(&b, "at t = ");
        rps3_sb_display(&b, t);
        rps3_sb_puts(&b, " s ");
        if (trajectory_mode(inst) && inst->data.motion != NULL) {
            rps3_sb_printf(&b, "the motion file %s (trajectory = 1) gives the motion",
                           rps3_motion_path(inst->data.motion));
        } else if (trajectory_mode(inst)) {
            rps3_sb_puts(&b, "the built-in trajectory (trajectory = 1) gives the motion");
        } else {
            rps3_sb_puts(&b, "the inputs give the motion");
        }
        rps3_sb_puts(&b, " (z, beta, gamma, zd, betad, gammad, zdd, betadd, gammadd) = ");
        rps3_sb_debug_array(&b, s, RPS3_N_STATE);
        rps3_sb_puts(&b, ", which is refused: ");
        rps3_sb_puts(&b, why);
        return 1;
    }
    return rps3_make_slots(inst, s, design, t, out, err, size);
}

/* The motion file, read when trajectory = 1 names one. */
static rps3_result inverse_exit_initialization(rps3_instance *inst, const rps3_params *p,
                                               const double x[RPS3_N_X], char *msg, size_t size)
{
    (void)x;
    if (trajectory_mode(inst) && inst->data.motion_file != NULL &&
        inst->data.motion_file[0] != '\0') {
        inst->data.motion =
            rps3_motion_load(&inst->cb, inst->resources_dir, inst->data.motion_file, p, msg, size);
        if (inst->data.motion == NULL) {
            return RPS3_ERROR;
        }
    }
    return RPS3_OK;
}

static int inverse_motion_from_inputs(const rps3_instance *inst)
{
    return rps3_role_value(inst, RPS3_ROLE_TRAJECTORY, 0) == 0.0;
}

static rps3_result inverse_set_input_derivatives(rps3_instance *inst,
                                                 const fmi2ValueReference *vr, size_t n,
                                                 const fmi2Integer *order, const double *values,
                                                 char *msg, size_t size)
{
    (void)vr;
    (void)n;
    (void)order;
    (void)values;
    rps3_msg(msg, size,
             "%s: not supported by %s (canInterpolateInputs = false): its outputs depend on "
             "the inputs at the communication point only",
             "fmi2SetRealInputDerivatives", rps3_model_id(inst));
    return RPS3_ERROR;
}

/* The inverse FMU holds its inputs over the step (or follows its trajectory to the end of the
 * step): the motion at the end must be inside the workspace. */
static rps3_result inverse_do_step(rps3_instance *inst, const rps3_params *p, double tc,
                                   double h, char *msg, size_t size)
{
    double out[RPS3_N_OUTPUT_SLOTS];
    char why[RPS3_MSG_MAX];
    if (rps3_outputs_at(inst, p, tc + h, out, why, sizeof why)) {
        rps3_step_discarded(msg, size, tc, h, inst->data.time, why);
        return RPS3_DISCARD;
    }
    return RPS3_OK;
}

/* The derivatives along (ds, dw) by rps3_kernel_design_tangent; the hydraulic quantities by
 * the chain rule on the branch their values use. */
static void inverse_tangent(const rps3_instance *inst, const rps3_params *ld, double t,
                            const double out[RPS3_N_OUTPUT_SLOTS], rps3_seed *seed,
                            double d[RPS3_N_OUTPUT_SLOTS])
{
    double s[RPS3_N_STATE], tangent[RPS3_KERNEL_DESIGN_TANGENT_OUT_LEN];
    int k;
    /* In trajectory mode the motion inputs are ignored: nothing depends on them. */
    if (rps3_role_value(inst, RPS3_ROLE_TRAJECTORY, 0) != 0.0) {
        for (k = 0; k < RPS3_N_STATE; k++) {
            seed->ds[k] = 0.0;
        }
    }
    /* The point was evaluated and checked by outputs_at: its forces and leg rates are
     * the slots the hydraulic chain rule needs. */
    inverse_state(inst, t, s);
    rps3_kernel_design_tangent(ld->set.model, s, seed->ds, seed->dw, tangent);
    /* The design outputs (forces, kinematics, reactions) in DesignOutput order. */
    memcpy(d, tangent, (RPS3_N_INVERSE_OUT + RPS3_N_REACTIONS) * sizeof d[0]);
    if (ld->set.has_hydraulics) {
        double a_cap, a_ann;
        hydraulic_areas(ld->set.hydraulics, &a_cap, &a_ann);
        for (k = 0; k < 3; k++) {
            double fk = out[RPS3_OUT_FORCE + k], ldk = out[RPS3_OUT_LEG_RATE + k];
            double dfk = d[RPS3_OUT_FORCE + k], dldk = d[RPS3_OUT_LEG_RATE + k];
            double dp = (fk >= 0.0 ? 1.0 / a_cap : -1.0 / a_ann) * dfk;
            d[RPS3_SLOT_HYDRAULICS + RPS3_HYD_PRESSURE + k] = dp;
            d[RPS3_SLOT_HYDRAULICS + RPS3_HYD_SIDE + k] = 0.0;
            d[RPS3_SLOT_HYDRAULICS + RPS3_HYD_FLOW + k] = (ldk >= 0.0 ? a_cap : -a_ann) * dldk;
            d[RPS3_SLOT_HYDRAULICS + RPS3_HYD_POWER + k] = dfk * ldk + fk * dldk;
            d[RPS3_SLOT_HYDRAULICS + RPS3_HYD_MARGIN + k] = ld->set.has_supply ? -dp : 0.0;
        }
    }
    /* traj_* is the motion input itself. */
    for (k = 0; k < RPS3_N_STATE; k++) {
        d[RPS3_SLOT_MOTION + k] = seed->ds[k];
    }
}

const rps3_model_ops rps3_inverse_model = {
    0,
    inverse_start_state,
    inverse_holding_forces,
    inverse_home_design,
    inverse_outputs_at,
    inverse_exit_initialization,
    inverse_motion_from_inputs,
    inverse_set_input_derivatives,
    inverse_do_step,
    inverse_tangent,
};
