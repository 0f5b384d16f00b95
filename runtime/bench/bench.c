/* bench.c - calls per second of the C runtime: ss_map_twist, ss_map_inverse and ss_pose_step
 * on the U.T.A.R. map (utar_map.h from skidsteer export c), for benchmarks/runtime_bench.py.
 *
 *   cc -std=c99 -O2 -D_POSIX_C_SOURCE=199309L -I. -Igen bench.c skidsteer.c -lm -o bench
 *   ./bench [SECONDS_PER_FIGURE]
 *
 * Inputs are 4096 points drawn in the grid with a fixed linear congruential generator:
 * side speeds for the twist, the twists of other points (all reachable) for the inverse,
 * twists and 10 ms steps for the pose. Each figure is the best of 5 timed passes, timed in
 * the process's CPU time (CLOCK_PROCESS_CPUTIME_ID). Prints one JSON object. A checksum of the results keeps the compiler from dropping the work.
 */
#include <stdio.h>
#include <time.h>

#include "skidsteer.h"
#define UTAR_MAP_STATIC
#include "utar_map.h"

#define N 4096

/* CPU time of this process: other processes on the machine do not count against it */
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static unsigned long lcg_state = 12345u;
static double uniform(double lo, double hi)
{
    lcg_state = (lcg_state * 1103515245u + 12345u) & 0x7fffffffu;
    return lo + (hi - lo) * (double)lcg_state / 2147483648.0;
}

static ss_real vl[N], vr[N], req_f[N], req_y[N];
static ss_twist tw[N];
static volatile double sink;

/* best calls per second of pass(), over 5 passes of at least `seconds` / 5 each */
static double rate(long (*pass)(void), double seconds)
{
    double best = 0;
    int k;
    for (k = 0; k < 5; k++) {
        long calls = 0;
        double t0 = now(), t;
        do {
            calls += pass();
            t = now() - t0;
        } while (t < seconds / 5);
        if (calls / t > best)
            best = calls / t;
    }
    return best;
}

static long pass_twist(void)
{
    double acc = 0;
    int k;
    ss_twist t;
    for (k = 0; k < N; k++) {
        if (ss_map_twist(&utar_map, vl[k], vr[k], &t) == SS_OK)
            acc += (double)t.yaw_rate;
    }
    sink += acc;
    return N;
}

static long inverse_evals;
static long pass_inverse(void)
{
    double acc = 0;
    int k;
    ss_real a = 0, b = 0;
    for (k = 0; k < N; k++) {
        if (ss_map_inverse(&utar_map, req_f[k], req_y[k], &a, &b) == SS_OK)
            acc += (double)(a - b);
    }
    sink += acc;
    return N;
}

static long pass_pose(void)
{
    ss_pose p = {0, 0, 0, 0};
    int k;
    long bad = 0;
    for (k = 0; k < N; k++)
        bad += ss_pose_step(&p, &tw[k], (ss_real)0.01) != SS_OK;
    sink += (double)(p.x + p.y + p.yaw) + (double)bad;
    return N;
}

int main(int argc, char **argv)
{
    double seconds = 1.0;
    double r_twist, r_inverse, r_pose;
    long ok = 0, evals = 0;
    int k;
    if (argc > 1 && sscanf(argv[1], "%lf", &seconds) != 1)
        return 2;
    for (k = 0; k < N; k++) {
        ss_real a = (ss_real)uniform(-0.5, 0.5), b = (ss_real)uniform(-0.5, 0.5);
        vl[k] = (ss_real)uniform(-0.5, 0.5);
        vr[k] = (ss_real)uniform(-0.5, 0.5);
        if (ss_map_twist(&utar_map, a, b, &tw[k]) != SS_OK)
            return 1;
        req_f[k] = tw[k].V_F;
        req_y[k] = tw[k].yaw_rate;
    }
    for (k = 0; k < N; k++) { /* the inverse's work on these requests */
        ss_real a, b;
        ss_inverse_info info;
        if (ss_map_inverse_ex(&utar_map, req_f[k], req_y[k], NULL, &a, &b, &info) == SS_OK)
            ok++;
        evals += info.evaluations;
    }
    r_twist = rate(pass_twist, seconds);
    r_inverse = rate(pass_inverse, seconds);
    r_pose = rate(pass_pose, seconds);
    (void)inverse_evals;
    printf("{\"real\": \"%s\", \"twist_per_second\": %.6g, \"inverse_per_second\": %.6g, "
           "\"pose_step_per_second\": %.6g, \"inverse_solved\": %ld, \"inverse_requests\": %d, "
           "\"inverse_mean_evaluations\": %.4g, \"checksum\": %.6g}\n",
           sizeof(ss_real) == sizeof(float) ? "float" : "double", r_twist, r_inverse, r_pose,
           ok, N, (double)evals / N, sink);
    return ok == N ? 0 : 1;
}
