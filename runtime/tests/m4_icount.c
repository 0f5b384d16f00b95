/* m4_icount.c - instructions per call of the Cortex-M4F build (runtime/m4_icount.sh): the
 * runtime, the U.T.A.R. map and this file, compiled with arm-none-eabi-gcc -Os for the
 * Cortex-M4F and linked with newlib-nano, run under qemu-arm one instruction per block;
 * m4_icount.sh counts the instructions executed between consecutive calls of mark() and
 * subtracts the empty pair's count (the calls of mark themselves). Inputs come from
 * volatile variables so that nothing is computed at compile time. WORST_* (the fuzzer's
 * worst inverse request, from count_ops) are given with -D. */
#include <stddef.h>

#include "skidsteer.h"
#include "utar_map.h"

#ifndef WORST_F
#define WORST_F 0.7383
#define WORST_Y 1.1038
#define WORST_G0 -0.3893
#define WORST_G1 0.1927
#endif

__attribute__((noinline)) void mark(void);
__attribute__((noinline)) void mark(void) { __asm__ volatile("" ::: "memory"); }

volatile ss_real in[12] = {(ss_real)0.1,     (ss_real)0.2,  (ss_real)0.01, (ss_real)0.4,
                           (ss_real)3.0,     (ss_real)WORST_F, (ss_real)WORST_Y,
                           (ss_real)WORST_G0, (ss_real)WORST_G1, (ss_real)0.3, (ss_real)0.25,
                           (ss_real)0.0};
volatile ss_real sink;
volatile int status;

int main(void);
int main(void)
{
    ss_twist t = {0, 0, 0}, t2 = {0, 0, 0};
    ss_pose p = {0, 0, 0, 0};
    ss_real l = 0, r = 0, g[2];
    ss_inverse_options opt = {NULL, 0};
    ss_adapt_config cfg = ss_adapt_config_default();
    ss_adapt_state ad;
    int s = 0;
    cfg.b_prior = (ss_real)0.8, cfg.b_prior_sigma = (ss_real)0.1;
    s |= (int)ss_adapt_init(&ad, &cfg);
    s |= (int)ss_map_twist(&utar_map, in[9], in[10], &t2); /* a reachable request */
    mark();
    mark(); /* 0: the empty pair */
    s |= (int)ss_map_twist(&utar_map, in[0], in[1], &t);
    mark(); /* 1: twist */
    t.yaw_rate = in[3];
    s |= (int)ss_pose_step(&p, &t, in[2]);
    mark(); /* 2: pose step, small angle (0.004 rad) */
    t.yaw_rate = in[4];
    s |= (int)ss_pose_step(&p, &t, in[2]);
    mark(); /* 3: pose step, 0.03 rad (sin and cos of the angle) */
    s |= (int)ss_map_inverse(&utar_map, t2.V_F, t2.yaw_rate, &l, &r);
    mark(); /* 4: inverse, reachable request, default start */
    g[0] = l + (ss_real)0.02, g[1] = r - (ss_real)0.02;
    opt.guess = g;
    s |= (int)ss_map_inverse_opt(&utar_map, t2.V_F, t2.yaw_rate, &opt, &l, &r, NULL);
    mark(); /* 5: inverse, warm-started 0.02 m/s from the answer */
    g[0] = in[7], g[1] = in[8];
    opt.guess = g;
#ifdef SS_REAL_FLOAT /* in double (software double) this call alone traces ~13 M instructions */
    s |= (int)ss_map_inverse_opt(&utar_map, in[5], in[6], &opt, &l, &r, NULL) == SS_OK;
#endif
    mark(); /* 6: inverse, the fuzzer's worst request (float build only) */
    opt.max_evaluations = 12;
    s |= (int)ss_map_inverse_opt(&utar_map, in[5], in[6], &opt, &l, &r, NULL) == SS_OK;
    mark(); /* 7: the same with a budget of 12 evaluations */
    s |= (int)ss_adapt_update(&ad, &cfg, in[0], in[9], in[11] + (ss_real)0.25, in[2], in[1]);
    mark(); /* 8: adaptation update (yaw and gain) */
    s |= (int)ss_equivalent_twist((ss_real)0.8, 1, in[0], in[1], &t);
    mark(); /* 9: equivalent drive */
    sink = p.x + p.y + p.yaw + l + r + t.yaw_rate + ad.k;
    status = s;
    return 0;
}
