/* closed_loop.c: computed-torque control of the 3-RPS platform on the C ABI, for the PLC user.
 *
 * The plant is the robot's forward dynamics (rps3_forward_dynamics), integrated with RK4 at
 * the control period; the controller runs every 1 ms on the measured state:
 *
 *     qdd_cmd = qdd_ref + Kd (qd_ref - qd) + Kp (q_ref - q),    u = F(q, qd, qdd_cmd)
 *
 * with F the inverse dynamics at the measured state (rps3_inverse_dynamics): the feedback
 * linearises the robot into three decoupled double integrators, and Kp = w^2, Kd = 2 w
 * (critically damped) place their poles at the bandwidth w = 2 pi * 2 Hz. The reference is
 * the paper trajectory (z = 0.516 m, beta = 0.03 sin t, gamma = 0.03 cos t) for 20 s.
 *
 * Driven by forces alone the robot is open-loop unstable (MODEL.md section 13: eigenvalues
 * up to +2.2 1/s): `--open-loop` applies the exact feedforward forces F(q_ref, qd_ref,
 * qdd_ref) without feedback, and the error grows until the state leaves the workspace.
 * `--mass-factor K` multiplies the plant's platform mass by K (the controller keeps the
 * nominal model): a model error the feedback has to absorb.
 *
 * Prints the largest tracking errors; exit status 0, or 1 on a library error (printed). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rps3.h"

#define PI 3.14159265358979323846

static void reference(double t, double q[3], double qd[3], double qdd[3]) {
    q[0] = 0.516; q[1] = 0.03 * sin(t); q[2] = 0.03 * cos(t);
    qd[0] = 0.0; qd[1] = 0.03 * cos(t); qd[2] = -0.03 * sin(t);
    qdd[0] = 0.0; qdd[1] = -0.03 * sin(t); qdd[2] = -0.03 * cos(t);
}

/* One RK4 step of the plant with the force u held; 0 or the library's status, with the
 * refused stage state in fail_q, fail_qd. */
static int rk4(const struct rps3_params *p, double q[3], double qd[3], const double u[3], double h,
               double fail_q[3], double fail_qd[3]) {
    double kq[4][3], kv[4][3], qs[3], vs[3];
    const double w[4] = {0.0, 0.5, 0.5, 1.0};
    int s, i, status;
    for (s = 0; s < 4; s++) {
        for (i = 0; i < 3; i++) {
            qs[i] = q[i] + (s ? w[s] * h * kq[s - 1][i] : 0.0);
            vs[i] = qd[i] + (s ? w[s] * h * kv[s - 1][i] : 0.0);
        }
        status = rps3_forward_dynamics(p, qs, vs, u, kv[s]);
        if (status != RPS3_OK) {
            memcpy(fail_q, qs, sizeof qs);
            memcpy(fail_qd, vs, sizeof vs);
            return status;
        }
        for (i = 0; i < 3; i++) {
            kq[s][i] = vs[i];
        }
    }
    for (i = 0; i < 3; i++) {
        q[i] += h / 6.0 * (kq[0][i] + 2.0 * kq[1][i] + 2.0 * kq[2][i] + kq[3][i]);
        qd[i] += h / 6.0 * (kv[0][i] + 2.0 * kv[1][i] + 2.0 * kv[2][i] + kv[3][i]);
    }
    return RPS3_OK;
}

int main(int argc, char **argv) {
    struct rps3_params model, plant;
    const double h = 1e-3, t_end = 20.0, w = 2.0 * PI * 2.0;
    const double kp = w * w, kd = 2.0 * w;
    double q[3], qd[3], q_ref[3], qd_ref[3], qdd_ref[3], qdd_cmd[3], u[3], err[3] = {0, 0, 0};
    double fail_q[3], fail_qd[3];
    double mass_factor = 1.0;
    int open_loop = 0, a, i, status;
    long k, steps = (long)(t_end / h + 0.5);
    char msg[256];

    for (a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--open-loop") == 0) {
            open_loop = 1;
        } else if (strcmp(argv[a], "--mass-factor") == 0 && a + 1 < argc) {
            mass_factor = atof(argv[++a]);
        } else {
            fprintf(stderr, "usage: %s [--open-loop] [--mass-factor K]\n", argv[0]);
            return 2;
        }
    }
    if (rps3_params_paper(&model) != RPS3_OK) {
        return 1;
    }
    plant = model;
    plant.platform.mass *= mass_factor;
    if (rps3_params_validate(&plant, msg, sizeof msg) != RPS3_OK) {
        fprintf(stderr, "plant parameters: %s\n", msg);
        return 1;
    }
    reference(0.0, q, qd, qdd_ref);
    printf("controller: computed torque, bandwidth %.3f rad/s (2 Hz), Kp = %.2f 1/s^2, Kd = %.3f 1/s, period %g s\n",
           w, kp, kd, h);
    printf("mode: %s, plant platform mass x %g\n", open_loop ? "open loop (feedforward only)" : "closed loop", mass_factor);
    for (k = 0; k < steps; k++) {
        double t = k * h;
        reference(t, q_ref, qd_ref, qdd_ref);
        for (i = 0; i < 3; i++) {
            double e = fabs(q_ref[i] - q[i]);
            if (e > err[i]) {
                err[i] = e;
            }
            qdd_cmd[i] = qdd_ref[i] + (open_loop ? 0.0 : kd * (qd_ref[i] - qd[i]) + kp * (q_ref[i] - q[i]));
        }
        status = open_loop ? rps3_inverse_dynamics(&model, q_ref, qd_ref, qdd_ref, u)
                           : rps3_inverse_dynamics(&model, q, qd, qdd_cmd, u);
        memcpy(fail_q, q, sizeof q);
        memcpy(fail_qd, qd, sizeof qd);
        if (status == RPS3_OK) {
            status = rk4(&plant, q, qd, u, h, fail_q, fail_qd);
        }
        if (status != RPS3_OK) {
            rps3_forward_dynamics_explain(&plant, fail_q, fail_qd, u, msg, sizeof msg);
            printf("left the workspace at t = %.3f s: %s\n", t, msg);
            printf("max error: z %.3e m, beta %.3e rad, gamma %.3e rad\n", err[0], err[1], err[2]);
            return open_loop ? 0 : 1;
        }
    }
    printf("tracked %g s\n", t_end);
    printf("max error: z %.3e m, beta %.3e rad, gamma %.3e rad\n", err[0], err[1], err[2]);
    return 0;
}
