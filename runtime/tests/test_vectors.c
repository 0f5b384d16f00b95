/* test_vectors.c - the C runtime against test vectors written by the Python package
 * (runtime/tests/vectors.py), plus the C-only contract (statuses, untouched outputs,
 * malformed maps, loop bounds).
 *
 * Usage: test_vectors DIR     (DIR holds twist.txt, inverse.txt, pose.txt, odometry.txt,
 *                              equivalent.txt and the NAME_map.h headers it was built with)
 * Prints one line per file and the closing line "N passed, N failed"; exit status 0 only if
 * nothing failed and every file had vectors.
 *
 * Tolerances (skidsteer.h, "Precision"): double |c - p| <= 1e-12 max(1, |p|); float:
 * twist 1e-5 max(|p|, largest |table value|), inverse 1e-5 max(1, |grid speeds|), pose step
 * 1e-5 max(1, |pose|, |step|), equivalent 1e-5 max(1, |p|); odometry runs: the bound written
 * with each step (vectors.py odometry_bound).
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "skidsteer.h"

/* one program, one file: each map's tables private to it */
#define FWD_MAP_STATIC
#define HOLES_MAP_STATIC
#define ROUGH_MAP_STATIC
#define ROW_MAP_STATIC
#define UTAR_MAP_STATIC
#define WARTHOG_MAP_STATIC
#include "fwd_map.h"
#include "holes_map.h"
#include "rough_map.h"
#include "row_map.h"
#include "utar_map.h"
#include "warthog_map.h"

#ifdef SS_REAL_FLOAT
#define REAL_NAME "float"
#define REL 1e-5
#else
#define REAL_NAME "double"
#define REL 1e-12
#endif

#define SENTINEL ((ss_real)12345.0)

static const char *const STATUS_NAMES[] = {"SS_OK", "SS_OUTSIDE", "SS_NOT_FINITE",
                                           "SS_INFEASIBLE", "SS_NO_CONVERGENCE",
                                           "SS_UNCONVERGED_CELL", "SS_BAD_ARGUMENT"};

typedef struct {
    const char *name;
    const ss_map *map;
    double tab[3]; /* largest |V_F|, |V_S|, |yaw_rate| at converged points */
    double scale;  /* max(1, |lo|, |hi|) over both axes */
} test_map;

static test_map MAPS[] = {{"utar", &utar_map, {0, 0, 0}, 0},
                          {"warthog", &warthog_map, {0, 0, 0}, 0},
                          {"holes", &holes_map, {0, 0, 0}, 0},
                          {"row", &row_map, {0, 0, 0}, 0},
                          {"rough", &rough_map, {0, 0, 0}, 0},
                          {"fwd", &fwd_map, {0, 0, 0}, 0}};
#define N_MAPS (sizeof MAPS / sizeof MAPS[0])

static long passed, failed;
static int verbose_failures = 20;

static void fail(const char *what, const char *line)
{
    failed++;
    if (verbose_failures-- > 0)
        fprintf(stderr, "FAIL %s: %s\n", what, line);
}

static void check(int ok, const char *what, const char *line)
{
    if (ok)
        passed++;
    else
        fail(what, line);
}

static double dmax(double a, double b) { return a > b ? a : b; }
static volatile double zero_volatile = 0;
static double zero_for_nan(void) { return zero_volatile; }
static int ss__test_finite(ss_real x) { return isfinite((double)x) != 0; }

static void init_maps(void)
{
    size_t k;
    long i, n;
    for (k = 0; k < N_MAPS; k++) {
        const ss_map *m = MAPS[k].map;
        n = (long)m->v1.n * m->v2.n;
        for (i = 0; i < n; i++) {
            if (m->converged != NULL && !m->converged[i])
                continue;
            MAPS[k].tab[0] = dmax(MAPS[k].tab[0], fabs((double)m->V_F[i]));
            MAPS[k].tab[1] = dmax(MAPS[k].tab[1], fabs((double)m->V_S[i]));
            MAPS[k].tab[2] = dmax(MAPS[k].tab[2], fabs((double)m->yaw_rate[i]));
        }
        MAPS[k].scale = dmax(dmax(1.0, dmax(fabs((double)m->v1.lo), fabs((double)m->v1.hi))),
                             dmax(fabs((double)m->v2.lo), fabs((double)m->v2.hi)));
    }
}

static test_map *find_map(const char *name)
{
    size_t k;
    for (k = 0; k < N_MAPS; k++)
        if (strcmp(MAPS[k].name, name) == 0)
            return &MAPS[k];
    return NULL;
}

static int parse_status(const char *s)
{
    int k;
    for (k = 0; k < 7; k++)
        if (strcmp(s, STATUS_NAMES[k]) == 0)
            return k;
    return -1;
}

/* split a line into at most max fields (in place) */
static int split(char *line, char **f, int max)
{
    int n = 0;
    char *tok = strtok(line, " \t\r\n");
    while (tok != NULL && n < max) {
        f[n++] = tok;
        tok = strtok(NULL, " \t\r\n");
    }
    return n;
}

static double num(const char *s) { return strtod(s, NULL); }

static FILE *open_in(const char *dir, const char *name)
{
    char path[1024];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "r");
    if (f == NULL)
        fprintf(stderr, "cannot open %s\n", path);
    return f;
}

/* c - p as an angle, into [-pi, pi] (both wrapped; near +-pi float and double may wrap
 * to opposite ends) */
static double angle_diff(double c, double p)
{
    double d = c - p;
    const double two_pi = 6.283185307179586;
    if (d > 3.141592653589793)
        d -= two_pi;
    else if (d < -3.141592653589793)
        d += two_pi;
    return d;
}

/* |c - p| within tol; both NaN counts as equal */
static int close_to(double c, double p, double tol)
{
    if (p != p)
        return c != c;
    return fabs(c - p) <= tol;
}

static double worst_ratio; /* largest |c - p| / tol seen in the current file */
static double worst_abs;

static int within(double c, double p, double tol)
{
    if (p == p && c == c) {
        double d = fabs(c - p);
        if (d > worst_abs)
            worst_abs = d;
        if (tol > 0 && d / tol > worst_ratio)
            worst_ratio = d / tol;
    }
    return close_to(c, p, tol);
}

static void report(const char *file, long n)
{
    printf("%-15s %6ld vectors  max |C - Python| %.3g  (%.3g of the tolerance)\n", file, n,
           worst_abs, worst_ratio);
    worst_abs = worst_ratio = 0;
}

/* ----- twist -------------------------------------------------------------------------- */
static long run_twist(const char *dir)
{
    char buf[1024], copy[1024], *f[8];
    long n = 0;
    FILE *in = open_in(dir, "twist.txt");
    if (in == NULL)
        return 0;
    while (fgets(buf, sizeof buf, in) != NULL) {
        test_map *tm;
        ss_twist tw = {SENTINEL, SENTINEL, SENTINEL};
        int st, want, q;
        if (buf[0] == '#')
            continue;
        memcpy(copy, buf, sizeof buf);
        if (split(buf, f, 8) != 7 || (tm = find_map(f[0])) == NULL
            || (want = parse_status(f[3])) < 0) {
            fail("twist: malformed line", copy);
            continue;
        }
        n++;
        st = ss_map_twist(tm->map, (ss_real)num(f[1]), (ss_real)num(f[2]), &tw);
        check(st == want, "twist status", copy);
        if (st != SS_OK || want != SS_OK) {
            check(tw.V_F == SENTINEL && tw.V_S == SENTINEL && tw.yaw_rate == SENTINEL,
                  "twist output touched on failure", copy);
            continue;
        }
        for (q = 0; q < 3; q++) {
            double c = q == 0 ? tw.V_F : (q == 1 ? tw.V_S : tw.yaw_rate);
            double p = num(f[4 + q]);
#ifdef SS_REAL_FLOAT
            double tol = REL * dmax(fabs(p), tm->tab[q]);
#else
            double tol = REL * dmax(1.0, fabs(p));
#endif
            check(within(c, p, tol), "twist value", copy);
        }
    }
    fclose(in);
    report("twist.txt", n);
    return n;
}

/* ----- inverse ------------------------------------------------------------------------ */
static long max_evals_seen, max_iters_seen;

static long run_inverse(const char *dir)
{
    char buf[1024], copy[1024], *f[12];
    long n = 0;
    FILE *in = open_in(dir, "inverse.txt");
    if (in == NULL)
        return 0;
    while (fgets(buf, sizeof buf, in) != NULL) {
        test_map *tm;
        ss_real vl = SENTINEL, vr = SENTINEL, guess[2];
        ss_inverse_info info;
        int st, want, its, has_guess;
        double tol;
        if (buf[0] == '#')
            continue;
        memcpy(copy, buf, sizeof buf);
        if (split(buf, f, 12) != 10 || (tm = find_map(f[0])) == NULL
            || (want = parse_status(f[6])) < 0) {
            fail("inverse: malformed line", copy);
            continue;
        }
        n++;
        has_guess = atoi(f[3]);
        guess[0] = (ss_real)num(f[4]);
        guess[1] = (ss_real)num(f[5]);
        its = atoi(f[9]);
        st = ss_map_inverse_ex(tm->map, (ss_real)num(f[1]), (ss_real)num(f[2]),
                               has_guess ? guess : NULL, &vl, &vr, &info);
        check(st == want, "inverse status", copy);
        check(info.evaluations <= 2 + SS_INVERSE_MAX_ITER * SS_INVERSE_MAX_HALVINGS
                  && info.iterations <= SS_INVERSE_MAX_ITER,
              "inverse loop bound", copy);
        if (info.evaluations > max_evals_seen)
            max_evals_seen = info.evaluations;
        if (info.iterations > max_iters_seen)
            max_iters_seen = info.iterations;
        if (its >= 0 && want != SS_NOT_FINITE && want != SS_BAD_ARGUMENT)
            check(info.iterations == its, "inverse iterations", copy);
        if (!has_guess) { /* the plain entry point gives the same */
            ss_real a = SENTINEL, b = SENTINEL;
            int st2 = ss_map_inverse(tm->map, (ss_real)num(f[1]), (ss_real)num(f[2]), &a, &b);
            check(st2 == st && (st != SS_OK || (a == vl && b == vr)), "ss_map_inverse", copy);
        }
        if (st != SS_OK || want != SS_OK) {
            check(vl == SENTINEL && vr == SENTINEL, "inverse output touched on failure", copy);
            continue;
        }
#ifdef SS_REAL_FLOAT
        tol = REL * tm->scale;
#else
        tol = REL * dmax(1.0, fabs(num(f[7])));
        check(within(vl, num(f[7]), tol), "inverse v_left", copy);
        tol = REL * dmax(1.0, fabs(num(f[8])));
        check(within(vr, num(f[8]), tol), "inverse v_right", copy);
        continue;
#endif
        check(within(vl, num(f[7]), tol), "inverse v_left", copy);
        check(within(vr, num(f[8]), tol), "inverse v_right", copy);
    }
    fclose(in);
    report("inverse.txt", n);
    printf("                inverse: at most %ld Newton steps and %ld cell evaluations "
           "(bounds %d, %d)\n",
           max_iters_seen, max_evals_seen, SS_INVERSE_MAX_ITER,
           2 + SS_INVERSE_MAX_ITER * SS_INVERSE_MAX_HALVINGS);
    return n;
}

/* ----- pose --------------------------------------------------------------------------- */
static long run_pose(const char *dir)
{
    char buf[1024], copy[1024], *f[12];
    long n = 0;
    FILE *in = open_in(dir, "pose.txt");
    if (in == NULL)
        return 0;
    while (fgets(buf, sizeof buf, in) != NULL) {
        ss_pose p;
        ss_twist t;
        ss_real dt;
        double tol_xy, tol_yaw;
        if (buf[0] == '#')
            continue;
        memcpy(copy, buf, sizeof buf);
        if (split(buf, f, 12) != 10) {
            fail("pose: malformed line", copy);
            continue;
        }
        n++;
        p.x = (ss_real)num(f[0]), p.y = (ss_real)num(f[1]), p.yaw = (ss_real)num(f[2]);
        t.V_F = (ss_real)num(f[3]), t.V_S = (ss_real)num(f[4]), t.yaw_rate = (ss_real)num(f[5]);
        dt = (ss_real)num(f[6]);
#ifdef SS_REAL_FLOAT
        tol_xy = REL * dmax(dmax(1.0, dmax(fabs((double)p.x), fabs((double)p.y))),
                            fabs((double)dt) * (fabs((double)t.V_F) + fabs((double)t.V_S)));
        tol_yaw = REL * dmax(dmax(1.0, fabs((double)p.yaw)),
                             fabs((double)t.yaw_rate * (double)dt));
#endif
        check(ss_pose_step(&p, &t, dt) == SS_OK, "pose status", copy);
        check(p.yaw > -SS_PI && p.yaw <= SS_PI, "pose yaw wrapped", copy);
#ifndef SS_REAL_FLOAT
        tol_xy = REL * dmax(1.0, dmax(fabs(num(f[7])), fabs(num(f[8]))));
        tol_yaw = REL * dmax(1.0, fabs(num(f[9])));
#endif
        check(within(p.x, num(f[7]), tol_xy), "pose x", copy);
        check(within(p.y, num(f[8]), tol_xy), "pose y", copy);
        check(within(num(f[9]) + angle_diff(p.yaw, num(f[9])), num(f[9]), tol_yaw), "pose yaw",
              copy);
    }
    fclose(in);
    report("pose.txt", n);
    return n;
}

/* ----- odometry runs ------------------------------------------------------------------ */
static long run_odometry(const char *dir)
{
    char buf[1024], copy[1024], *f[12];
    long n = 0, left = 0;
    int runs = 0;
    test_map *tm = NULL;
    ss_pose pose = {0, 0, 0, 0};
    ss_real dt = 0;
    double worst_run = 0;
    FILE *in = open_in(dir, "odometry.txt");
    if (in == NULL)
        return 0;
    while (fgets(buf, sizeof buf, in) != NULL) {
        int nf;
        memcpy(copy, buf, sizeof buf);
        nf = split(buf, f, 12);
        if (nf == 8 && strcmp(f[0], "RUN") == 0) {
            check(left == 0, "odometry: run cut short", copy);
            tm = find_map(f[2]);
            left = atol(f[3]);
            dt = (ss_real)num(f[4]);
            pose.x = (ss_real)num(f[5]), pose.y = (ss_real)num(f[6]);
            pose.yaw = (ss_real)num(f[7]);
            runs++;
            if (tm == NULL)
                fail("odometry: unknown map", copy);
            continue;
        }
        if (nf != 7 || tm == NULL || left <= 0) {
            fail("odometry: malformed line", copy);
            continue;
        }
        {
            ss_twist tw;
            int st = ss_map_twist(tm->map, (ss_real)num(f[0]), (ss_real)num(f[1]), &tw);
            double tol_xy = num(f[5]), tol_yaw = num(f[6]);
            check(st == SS_OK, "odometry twist status", copy);
            check(ss_pose_step(&pose, &tw, dt) == SS_OK, "odometry step status", copy);
            n++;
            left--;
            if (fabs(pose.x - num(f[2])) / tol_xy > worst_run)
                worst_run = fabs(pose.x - num(f[2])) / tol_xy;
            check(within(pose.x, num(f[2]), tol_xy) && within(pose.y, num(f[3]), tol_xy)
                      && within(num(f[4]) + angle_diff(pose.yaw, num(f[4])), num(f[4]), tol_yaw),
                  "odometry pose", copy);
        }
    }
    fclose(in);
    check(left == 0 && runs > 0, "odometry: runs complete", "(end of file)");
    report("odometry.txt", n);
    return n;
}

/* ----- equivalent drive --------------------------------------------------------------- */
static long run_equivalent(const char *dir)
{
    char buf[1024], copy[1024], *f[12];
    long n = 0;
    FILE *in = open_in(dir, "equivalent.txt");
    if (in == NULL)
        return 0;
    while (fgets(buf, sizeof buf, in) != NULL) {
        int st, want, inv, q;
        ss_real b, g, x1, x2;
        double c[3], p[3];
        memcpy(copy, buf, sizeof buf);
        if (split(buf, f, 12) != 9 || (want = parse_status(f[5])) < 0) {
            fail("equivalent: malformed line", copy);
            continue;
        }
        n++;
        inv = strcmp(f[0], "inverse") == 0;
        b = (ss_real)num(f[1]), g = (ss_real)num(f[2]);
        x1 = (ss_real)num(f[3]), x2 = (ss_real)num(f[4]);
        if (inv) {
            ss_real l = SENTINEL, r = SENTINEL;
            st = ss_equivalent_inverse(b, g, x1, x2, &l, &r);
            c[0] = l, c[1] = r, c[2] = 0;
        } else {
            ss_twist t = {SENTINEL, SENTINEL, SENTINEL};
            st = ss_equivalent_twist(b, g, x1, x2, &t);
            c[0] = t.V_F, c[1] = t.V_S, c[2] = t.yaw_rate;
        }
        check(st == want, "equivalent status", copy);
        for (q = 0; q < 3; q++)
            p[q] = num(f[6 + q]);
        if (st != SS_OK || want != SS_OK) {
            check(c[0] == SENTINEL && c[1] == SENTINEL && (inv || c[2] == SENTINEL),
                  "equivalent output touched on failure", copy);
            continue;
        }
        for (q = 0; q < 3; q++)
            check(within(c[q], p[q], REL * dmax(1.0, fabs(p[q]))), "equivalent value", copy);
    }
    fclose(in);
    report("equivalent.txt", n);
    return n;
}

/* ----- hostile maps, requests and poses, each with its control ------------------------- */
#ifdef SS_REAL_FLOAT
#define REAL_MAX FLT_MAX
#else
#define REAL_MAX DBL_MAX
#endif

static void run_hostile(void)
{
    const char *msg = "(hostile)";
    static const ss_real big[4] = {REAL_MAX, REAL_MAX, REAL_MAX, REAL_MAX};
    static const ss_real one[4] = {1, 1, 1, 1};
    static const ss_real ramp[4] = {-1, 1, -0.5, 0.5};
    ss_map m2 = {{0, 1, 1, 2}, {0, 1, 1, 2}, big, big, big, NULL, (ss_real)0.25, 4};
    ss_map c2 = {{0, 1, 1, 2}, {0, 1, 1, 2}, one, one, ramp, NULL, (ss_real)0.25, 4};
    ss_twist tw = {SENTINEL, SENTINEL, SENTINEL};
    ss_real a = SENTINEL, b = SENTINEL;
    ss_inverse_info info;
    ss_inverse_options opt = {NULL, 0};
    ss_pose p, p0;
    int st;
    /* a 2 x 2 map of REAL_MAX: the interpolant overflows inside a cell (issue 21) */
    {
        int i, j, n_inf = 0;
        for (i = 0; i <= 20; i++)
            for (j = 0; j <= 20; j++) {
                tw.V_F = SENTINEL;
                st = ss_map_twist(&m2, (ss_real)(i / 20.0), (ss_real)(j / 20.0), &tw);
                n_inf += st == SS_NOT_FINITE;
                check((st == SS_NOT_FINITE && tw.V_F == SENTINEL)
                          || (st == SS_OK && ss__test_finite(tw.V_F)),
                      "MAX map: a twist is finite or SS_NOT_FINITE", msg);
            }
        check(n_inf > 0, "MAX map: some twists overflow (and say so)", msg);
    }
    check(ss_map_check(&m2) == SS_NOT_FINITE, "MAX map: check refuses it", msg);
    check(ss_map_check(&c2) == SS_OK && ss_map_twist(&c2, (ss_real)0.5, (ss_real)0.5, &tw)
              == SS_OK && tw.V_F == 1,
          "control: the same map of ones", msg);
    st = ss_map_inverse(&m2, 1, 0, &a, &b);
    check(st != SS_OK && a == SENTINEL, "MAX map: the inverse gives no answer", msg);
    /* a span lo = -MAX, hi = MAX overflows hi - lo */
    m2 = c2;
    m2.v1.lo = -REAL_MAX, m2.v1.hi = REAL_MAX, m2.v1.step = REAL_MAX;
    check(ss_map_check(&m2) == SS_BAD_ARGUMENT, "span -MAX..MAX: check refuses it", msg);
    st = ss_map_twist(&m2, (ss_real)1e30, 0, &tw);
    check(st == SS_NOT_FINITE || st == SS_OK, "span -MAX..MAX: twist status", msg);
    check(st != SS_OK || (ss__test_finite(tw.V_F) && ss__test_finite(tw.yaw_rate)),
          "span -MAX..MAX: an SS_OK twist is finite", msg);
    m2.v1.lo = -1e30f, m2.v1.hi = 1e30f, m2.v1.step = 2e30f;
    check(ss_map_check(&m2) == SS_OK, "control: a span of 2e30 is accepted", msg);
    /* n_points: the table length, and n1 n2 that overflows a 32-bit long */
    m2 = c2;
    m2.n_points = 3;
    check(ss_map_check(&m2) == SS_BAD_ARGUMENT && ss_map_twist(&m2, 0, 0, &tw)
              == SS_BAD_ARGUMENT,
          "n_points != n1 n2 refused", msg);
    m2.v1.n = 65536, m2.v2.n = 65536, m2.v1.step = (ss_real)(1.0 / 65535);
    m2.v2.step = m2.v1.step;
    m2.n_points = (long)(unsigned long)(65536UL * 65536UL % 4294967296UL); /* 0, as a 32-bit
                                                                              product wraps */
    check(ss_map_check(&m2) == SS_BAD_ARGUMENT, "65536 x 65536 with a wrapped count", msg);
    check(ss_map_check(&c2) == SS_OK, "control: n_points 4 of a 2 x 2 map", msg);
    /* the inverse's budget */
    opt.max_evaluations = 3;
    st = ss_map_inverse_opt(&utar_map, (ss_real)0.7, (ss_real)0.3, &opt, &a, &b, &info);
    check(st == SS_NO_CONVERGENCE && info.budget_hit == 1 && info.evaluations <= 3,
          "inverse: budget of 3 on an over-range request", msg);
    opt.max_evaluations = 0;
    st = ss_map_inverse_opt(&utar_map, (ss_real)0.2, (ss_real)0.1, &opt, &a, &b, &info);
    check(st == SS_OK && info.budget_hit == 0, "control: no budget, a reachable request", msg);
    opt.max_evaluations = 6;
    st = ss_map_inverse_opt(&utar_map, (ss_real)0.2, (ss_real)0.1, &opt, &a, &b, &info);
    check(st == SS_OK && info.evaluations <= 6, "control: a budget of 6 suffices", msg);
    opt.max_evaluations = -1;
    check(ss_map_inverse_opt(&utar_map, 0, 0, &opt, &a, &b, &info) == SS_BAD_ARGUMENT,
          "inverse: negative budget", msg);
    /* over-range requests stall quickly, also in float (strict descent) */
    {
        int k, worst = 0;
        for (k = 0; k < 40; k++) {
            ss_real vf = (ss_real)(0.55 + 0.01 * k), g[2] = {(ss_real)-0.5, (ss_real)-0.5};
            opt.guess = (k % 2) ? g : NULL;
            opt.max_evaluations = 0;
            st = ss_map_inverse_opt(&utar_map, vf, (ss_real)0.05 * (ss_real)(k % 7),
                                    &opt, &a, &b, &info);
            check(st == SS_INFEASIBLE || st == SS_NO_CONVERGENCE, "over-range status", msg);
            if (info.evaluations > worst)
                worst = info.evaluations;
        }
        opt.guess = NULL;
        check(worst <= 120, "over-range requests: at most 120 evaluations", msg);
        printf("                over-range requests (0.05..0.45 m/s beyond the grid): at most "
               "%d cell evaluations\n", worst);
    }
    /* poses: NaN in, huge yaw; the pose untouched; wrapping */
    p0.x = 1, p0.y = 2, p0.yaw = 3, p0.yaw_lo = 0;
    p = p0;
    tw.V_F = 1, tw.V_S = 0, tw.yaw_rate = (ss_real)(0.0 / zero_for_nan());
    check(ss_pose_step(&p, &tw, (ss_real)0.1) == SS_NOT_FINITE && p.x == 1 && p.yaw == 3,
          "pose step: NaN yaw rate", msg);
    tw.yaw_rate = 1;
    p.yaw = (ss_real)2e9;
    check(ss_pose_step(&p, &tw, (ss_real)0.1) == SS_NOT_FINITE && p.x == 1,
          "pose step: yaw beyond 1e9 rad", msg);
    p = p0;
    check(ss_pose_step(&p, &tw, (ss_real)0.5) == SS_OK && p.yaw > -SS_PI && p.yaw < 0,
          "control: 3 + 0.5 rad wraps to 3.5 - 2 pi", msg);
    check(fabs((double)p.yaw - (3.5 - 6.283185307179586)) < 1e-6, "wrapped value", msg);
}

/* ----- the C-only contract ------------------------------------------------------------ */
static void run_contract(void)
{
    ss_map bad;
    ss_twist tw = {SENTINEL, SENTINEL, SENTINEL};
    ss_real a = SENTINEL, b = SENTINEL;
    size_t k;
    int s, t;
    const char *msg = "(contract)";

    for (k = 0; k < N_MAPS; k++)
        check(ss_map_check(MAPS[k].map) == SS_OK, "ss_map_check of a test map", MAPS[k].name);
    /* malformed maps */
    bad = utar_map;
    bad.v1.step = 0;
    check(ss_map_twist(&bad, 0, 0, &tw) == SS_BAD_ARGUMENT, "step 0: twist", msg);
    check(ss_map_inverse(&bad, 0, 0, &a, &b) == SS_BAD_ARGUMENT, "step 0: inverse", msg);
    check(ss_map_check(&bad) == SS_BAD_ARGUMENT, "step 0: check", msg);
    bad = utar_map;
    bad.v2.n = 0;
    check(ss_map_twist(&bad, 0, 0, &tw) == SS_BAD_ARGUMENT, "n 0: twist", msg);
    bad = utar_map;
    bad.v1.lo = bad.v1.hi + 1;
    check(ss_map_twist(&bad, 0, 0, &tw) == SS_BAD_ARGUMENT, "lo > hi: twist", msg);
    bad = utar_map;
    bad.V_S = NULL;
    check(ss_map_twist(&bad, 0, 0, &tw) == SS_BAD_ARGUMENT, "NULL table: twist", msg);
    bad = utar_map;
    bad.half_track = 0;
    check(ss_map_inverse(&bad, 0, 0, &a, &b) == SS_BAD_ARGUMENT, "half_track 0", msg);
    bad = utar_map;
    bad.v1.step = (ss_real)(bad.v1.step * 1.01);
    check(ss_map_check(&bad) == SS_BAD_ARGUMENT, "inconsistent step: check", msg);
    check(tw.V_F == SENTINEL && a == SENTINEL && b == SENTINEL, "untouched outputs", msg);
    /* NULL pointers */
    check(ss_map_twist(NULL, 0, 0, &tw) == SS_BAD_ARGUMENT, "NULL map", msg);
    check(ss_map_twist(&utar_map, 0, 0, NULL) == SS_BAD_ARGUMENT, "NULL out", msg);
    check(ss_map_inverse(&utar_map, 0, 0, NULL, &b) == SS_BAD_ARGUMENT, "NULL v_left", msg);
    check(ss_map_inverse(&row_map, 0, 0, &a, &b) == SS_BAD_ARGUMENT, "inverse of n1 = 1",
          msg);
    check(ss_equivalent_twist(1, 1, 0, 0, NULL) == SS_BAD_ARGUMENT, "NULL out (eq.)", msg);
    check(ss_equivalent_inverse(1, 1, 0, 0, &a, NULL) == SS_BAD_ARGUMENT, "NULL (eq. inv)",
          msg);
    check(ss_pose_step(NULL, &tw, 1) == SS_BAD_ARGUMENT, "pose step: NULL pose", msg);
    run_hostile();
    /* overflow of the equivalent drive's output */
#ifdef SS_REAL_FLOAT
    check(ss_equivalent_twist(1e-30f, 1, -3e38f, 3e38f, &tw) == SS_NOT_FINITE, "overflow",
          msg);
#else
    check(ss_equivalent_twist(1e-300, 1, -1e308, 1e308, &tw) == SS_NOT_FINITE, "overflow",
          msg);
#endif
    /* status strings: distinct, never NULL */
    for (s = 0; s <= SS_BAD_ARGUMENT; s++) {
        check(ss_status_string((ss_status)s) != NULL, "status string", STATUS_NAMES[s]);
        for (t = 0; t < s; t++)
            check(strcmp(ss_status_string((ss_status)s), ss_status_string((ss_status)t)) != 0,
                  "status strings distinct", STATUS_NAMES[s]);
    }
    check(strcmp(ss_status_string((ss_status)99), "unknown status") == 0, "unknown status",
          msg);
    /* the inverse's answers give back the request (C against C) */
    {
        int i, j, n_ok = 0;
        for (i = 0; i < 40; i++)
            for (j = 0; j < 40; j++) {
                ss_real vl = (ss_real)(-0.45 + 0.9 * i / 39.0);
                ss_real vr = (ss_real)(-0.45 + 0.9 * j / 39.0);
                ss_twist want, got;
                ss_real l, r;
                if (ss_map_twist(&utar_map, vl, vr, &want) != SS_OK)
                    continue;
                if (ss_map_inverse(&utar_map, want.V_F, want.yaw_rate, &l, &r) != SS_OK)
                    continue;
                n_ok++;
                check(ss_map_twist(&utar_map, l, r, &got) == SS_OK, "round trip twist", msg);
                check(fabs((double)(got.V_F - want.V_F)) <= 1e3 * REL
                          && fabs((double)(got.yaw_rate - want.yaw_rate)) * 0.25 <= 1e3 * REL,
                      "inverse round trip", msg);
            }
        check(n_ok == 1600, "inverse round trip: every request solved", msg);
    }
}

int main(int argc, char **argv)
{
    long counts[5];
    int k, empty = 0;
    if (argc != 2) {
        fprintf(stderr, "usage: %s VECTOR_DIR\n", argv[0]);
        return 2;
    }
    init_maps();
    printf("skidsteer C runtime %s, ss_real = %s, vectors from %s\n", SS_VERSION, REAL_NAME,
           argv[1]);
    counts[0] = run_twist(argv[1]);
    counts[1] = run_inverse(argv[1]);
    counts[2] = run_pose(argv[1]);
    counts[3] = run_odometry(argv[1]);
    counts[4] = run_equivalent(argv[1]);
    run_contract();
    for (k = 0; k < 5; k++)
        if (counts[k] == 0)
            empty = 1;
    if (empty) {
        fprintf(stderr, "FAIL: a vector file is missing or empty\n");
        failed++;
    }
    printf("%ld passed, %ld failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
