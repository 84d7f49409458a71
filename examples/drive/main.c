/* examples/drive/main.c - a drive's control loop around the exported controller.

   The controller comes from `frictionlab export c` (the default --reference input, so the
   reference comes from this program's motion planner); it was generated for one sample period,
   FL_TS, and must be called exactly once per period - here from a timer interrupt at 1 kHz.
   What a real drive has in hardware is stubbed: the encoder, the force command (a DAC / current
   loop), the timer, and the axis itself - a mass with viscous friction,
       m x'' = u - b x'     (u held over each period: integrated exactly, no integration error).
   C99, no dynamic allocation:
       frictionlab export c baseline/pd --set simulation.loop=sampled --set simulation.Ts=1e-3 --out gen
       cc -std=c99 -Wall -Wextra -Werror -O2 -Igen -o drive main.c gen/fl_controller.c -lm
       ./drive                 (prints the tracking error; -DPLANT_M=... -DPLANT_B=... -DRUN_S=...)   */
#include <math.h>
#include <stdio.h>
#include "fl_controller.h"

#ifndef PLANT_M
#define PLANT_M 1.0          /* kg: the stub's moving mass */
#endif
#ifndef PLANT_B
#define PLANT_B 2.0          /* N*s/m: the stub's viscous friction (the controller does not know it) */
#endif
#ifndef RUN_S
#define RUN_S 10.0           /* s: how long the loop runs */
#endif
#define PLAN_A 0.5           /* m: the planner's sine amplitude */
#define PLAN_F 1.0           /* Hz: its frequency */
#define SETTLE_S 5.0         /* s: the error is reported from here on (the start-up transient decayed) */
#define TWO_PI 6.283185307179586

/* ---- the hardware stubs ------------------------------------------------------------------ */
static double axis_x, axis_v;          /* m, m/s: the axis (the plant stub's state) */
static volatile fl_real encoder_m;     /* m: the position latched at the sample instant */
static volatile fl_real command_N;     /* N: the force the drive applies until the next sample */

/* the axis over one period under the held force u: the exact solution of m x'' = u - b x' */
static void axis_advance(double u, double T)
{
    const double a = PLANT_B / PLANT_M, q = exp(-a * T), v_inf = u / PLANT_B;
    axis_x += v_inf * T + (axis_v - v_inf) * (1.0 - q) / a;
    axis_v = v_inf + (axis_v - v_inf) * q;
}

/* ---- the motion planner: x_d = A sin(2 pi f t) and its derivatives ------------------------ */
static void planner(double t, fl_real *x_d, fl_real *v_d, fl_real *a_d)
{
    const double w = TWO_PI * PLAN_F;
    *x_d = (fl_real)(PLAN_A * sin(w * t));
    *v_d = (fl_real)(PLAN_A * w * cos(w * t));
    *a_d = (fl_real)(-PLAN_A * w * w * sin(w * t));
}

/* ---- the controller task ------------------------------------------------------------------ */
static fl_state ctrl;
static long tick;                      /* samples since start */
static fl_real x_prev;                 /* m: the last encoder reading */
static double max_abs_e;               /* m: max |x - x_d| since SETTLE_S */

/* the timer interrupt, every FL_TS: read the encoder, estimate the velocity (backward
   difference), ask the planner for this sample's reference, step the controller, write the
   command.  Constant time, no allocation, no I/O. */
static void control_isr(void)
{
    const double t = (double)tick * FL_TS;
    const fl_real x = encoder_m;
    const fl_real v = tick > 0 ? (fl_real)((x - x_prev) / FL_TS) : (fl_real)0.0;
    fl_real x_d, v_d, a_d;
    planner(t, &x_d, &v_d, &a_d);
    command_N = fl_step(&ctrl, x, v, x_d, v_d, a_d);
    x_prev = x;
    if (t >= SETTLE_S && fabs((double)x - (double)x_d) > max_abs_e)
        max_abs_e = fabs((double)x - (double)x_d);
    tick++;
}

int main(void)
{
    const long n = (long)(RUN_S / FL_TS + 0.5);
    long k;
    fl_init(&ctrl);
    axis_x = 0.0;
    axis_v = 0.0;
    for (k = 0; k < n; k++) {       /* the timer: one interrupt per period, then the axis moves */
        encoder_m = (fl_real)axis_x;
        control_isr();
        axis_advance((double)command_N, FL_TS);
    }
    printf("sample period %g s (%g Hz), %ld samples, plant m = %g kg, b = %g N*s/m\n", (double)FL_TS,
           1.0 / (double)FL_TS, n, PLANT_M, PLANT_B);
    printf("max_abs_e %.6e m\n", max_abs_e);
    return 0;
}
