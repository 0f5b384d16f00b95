/* skidsteer.h - dependency-free C99 runtime of skidsteer (the Python package that models
 * skid-steered robots): the quasi-kinematic steady-state map of a skid-steered robot, its
 * inverse, the equivalent differential drive, exact-arc odometry and online adaptation of
 * the equivalent drive from encoders and a gyro. BSD-3-Clause.
 *
 * ==== Use (stb style: one header) =======================================================
 * In exactly one C or C++ file of the program:
 *     #define SKIDSTEER_IMPLEMENTATION
 *     #include "skidsteer.h"
 * (skidsteer.c is that file, two lines, for build systems that want a .c); everywhere
 * else include it plainly. Options, defined before every inclusion (the same everywhere):
 *   SS_REAL_FLOAT          ss_real is float instead of double (e.g. a Cortex-M4F)
 *   SKIDSTEER_STATIC       every function is static (SSDEF = static): for a program of one
 *                          file, or to keep the runtime private to the file that holds it
 *   SSDEF                  the linkage of every function, if you want another one
 *   SKIDSTEER_PREFIX       a prefix for the linker's names: with -DSKIDSTEER_PREFIX=acme_
 *                          the functions are still called ss_map_twist() etc. in source,
 *                          but the object file defines acme_ss_map_twist: two libraries
 *                          that both chose the short ss_ prefix can then be linked into one
 *                          program. Types (ss_map, ...) and macros (SS_...) are not renamed:
 *                          they never reach the linker.
 *   SS_NODISCARD           the attribute that makes an ignored status a warning (default
 *                          [[nodiscard]] in C++17 / C23, warn_unused_result on GCC/Clang);
 *                          define it empty to turn that off
 *   SS_INVERSE_MAX_ITER, SS_INVERSE_MAX_HALVINGS, SS_INVERSE_TOL, SS_INVERSE_TOL_FLOAT:
 *                          the inverse's limits (below)
 * A map is a header written by `skidsteer export c` (NAME_map.h, with its own
 * NAME_MAP_IMPLEMENTATION switch), or a struct ss_map of your own.
 *
 * ==== Changelog =========================================================================
 * 0.3.0  Online adaptation: an optional turning-resistance monitor from the motor currents
 *        (ss_adapt_update_currents; seven new ss_adapt_config fields, off by default;
 *        ss_adapt_state gains c_i, dv_hold, t_hold and flags, which names the monitors
 *        over their thresholds: SS_ADAPT_FLAG_YAW, _FORWARD, _TURNING). The two structs'
 *        layout changes (fields appended): rebuild everything that includes this header,
 *        and set the new config fields with ss_adapt_init's defaults first.
 * 0.2.0  Online adaptation (ss_adapt_*: recursive b_eq and forward gain from encoders and
 *        a gyro, with a consistency monitor). One header with SKIDSTEER_IMPLEMENTATION
 *        (skidsteer.c is now those two lines); SSDEF / SKIDSTEER_STATIC, SKIDSTEER_PREFIX,
 *        SS_NODISCARD on every function that returns a status. The implementation refuses
 *        -ffast-math / -ffinite-math-only builds (#error). ss_pose_step wraps yaw into
 *        (-pi, pi], returns a status and, in float, carries the heading's rounding in
 *        ss_pose.yaw_lo (new field); ss_map.n_points (new field) is checked against the
 *        axes; ss_map_twist gives SS_NOT_FINITE for a non-finite result; ss_map_check
 *        refuses spans that overflow and table values beyond +-SS_REAL_MAX/4. The inverse:
 *        ss_map_inverse_opt with a per-call evaluation budget (ss_inverse_options), the
 *        limits overridable, a line search that demands strict descent (in float
 *        1 - 1e-4 alpha rounds to 1), SS_NOT_FINITE for a map whose interpolant overflows.
 * 0.1.0  First version: ss_map_twist, ss_map_inverse, ss_map_inverse_ex (start guess,
 *        iteration report), ss_pose_step, ss_equivalent_*, ss_map_check; the C++17
 *        wrapper skidsteer.hpp; skidsteer.h and skidsteer.c.
 *
 * ==== Properties ========================================================================
 * - C99 (the implementation also compiles as C++; skidsteer.hpp wraps it for C++17). No
 *   dynamic allocation, no global or static mutable state, no I/O, no errno: every
 *   function is reentrant and thread-safe (maps are read-only; an ss_adapt_state belongs
 *   to its caller).
 * - From libm only sin, cos, fabs and sqrt (sinf, cosf, fabsf, sqrtf when SS_REAL_FLOAT;
 *   sqrt only in ss_adapt_b_eq / ss_adapt_gain); link -lm where the platform needs it.
 * - Every loop has a fixed upper bound; the worst-case operation count of each function is
 *   stated with it below ("flops": additions, subtractions, multiplications, divisions,
 *   negations and comparisons of ss_real values; libm calls counted apart; integer index
 *   arithmetic not counted). runtime/tests/count_ops.cpp checks every figure by compiling
 *   this runtime with a number type that counts, over the test vectors and a fuzzer.
 * - Needs IEEE-754 semantics: the implementation stops the build (#error) under
 *   -ffast-math or -ffinite-math-only (GCC and Clang define __FAST_MATH__ /
 *   __FINITE_MATH_ONLY__), which would optimise the NaN/inf checks away. Files that only
 *   include the header (callers) may use any flags. For results bit-identical to the
 *   Python package compile with -ffp-contract=off on a target with FMA instructions
 *   (GCC's default in -std=c99 mode, not in -std=gnu*; Clang fuses within an expression by
 *   default): a fused a*b+c changes the last bits only.
 *
 * ==== Precision =========================================================================
 * ss_real is double by default and float with -DSS_REAL_FLOAT (compile the implementation
 * and every file that includes a map with the same setting). Against the Python package
 * (tests in runtime/tests and tests/test_runtime.py):
 * - double: ss_map_twist, ss_map_inverse, ss_pose_step (its yaw wrapped as below) and the
 *   equivalent drive agree to 1e-12 (the same operations in the same order: in practice
 *   to the last bit or two); ss_adapt_* follows its spec operation by operation;
 * - float: ss_map_twist and ss_pose_step to 1e-5 relative (to the larger of |value| and
 *   the table's largest magnitude; of |pose| and the step); ss_map_inverse stops at the
 *   float tolerance SS_INVERSE_TOL_FLOAT below, and its answers are within 1e-5 of the
 *   grid's speed scale of Python's where they lie inside the grid (on maps whose
 *   interpolant folds, float rounding can lead Newton to another of its roots). Float
 *   odometry keeps its heading: one hour at 1 rad/s in 10 ms steps ends within 1e-6 rad of
 *   the exact heading of the same float inputs (runtime/tests/drift.c measures it).
 *
 * ==== Units and frames ==================================================================
 * SI units. Frames as ROS REP 103: body x forward, y left, z up; yaw counter-clockwise
 * positive. The reference point is the robot's centre of gravity (COG).
 * - v_left, v_right: side speeds in m/s, the circumferential speed of the left (right)
 *   wheels = wheel radius x wheel angular speed; v_left is the map's axis v1, v_right v2.
 * - ss_twist: the COG's body-frame velocity: V_F forward (m/s), V_S lateral, left
 *   positive (m/s), yaw_rate (rad/s).
 * - ss_pose: the COG's pose in the odometry frame: x, y (m), yaw (rad). ss_pose_step
 *   wraps yaw into (-SS_PI, SS_PI] (SS_PI the ss_real nearest pi).
 *
 * ==== Statuses ==========================================================================
 * Functions that can fail return an ss_status (SS_NODISCARD: ignoring it is a warning);
 * on anything but SS_OK their outputs are left untouched. ss_status_string() names each.
 *   SS_OK               success
 *   SS_OUTSIDE          a side speed is outside the map's grid [lo - tol, hi + tol] with
 *                       tol = 1e-9 max(1, |lo|, |hi|) (SteadyStateMap's bounds="error");
 *                       the map never extrapolates
 *   SS_NOT_FINITE       an input is NaN or +-inf, or a result would not be finite
 *                       (overflow)
 *   SS_INFEASIBLE       the inverse found no side speeds within the grid with that twist:
 *                       its Newton iteration stopped on the grid's edge (Python: "outside
 *                       the map")
 *   SS_NO_CONVERGENCE   the inverse's Newton iteration stopped inside the grid without
 *                       reaching the tolerance: after SS_INVERSE_MAX_ITER steps, when
 *                       SS_INVERSE_MAX_HALVINGS step halvings gave no descent (Python: "no
 *                       steady state with this twist found"), or when the call's
 *                       evaluation budget ran out (anywhere; ss_inverse_info.budget_hit)
 *   SS_UNCONVERGED_CELL the query needs a grid point whose steady state did not converge
 *                       (ss_map.converged[k] == 0); SteadyStateMap.twist raises
 *                       SolverError there (strict=True) or gives NaN (strict=False)
 *   SS_BAD_ARGUMENT     a NULL pointer, a malformed map (n < 1, step <= 0, lo > hi,
 *                       half_track <= 0, a NULL table, n_points != v1.n * v2.n or too
 *                       large to index; n < 2 for the inverse), b_eq / forward_gain not
 *                       > 0, a bad option or adaptation setting
 */
#ifndef SKIDSTEER_H
#define SKIDSTEER_H

#include <stddef.h> /* NULL, for the optional pointers of the API */

#define SS_VERSION "0.3.0"
#define SS_VERSION_MAJOR 0
#define SS_VERSION_MINOR 3
#define SS_VERSION_PATCH 0

#if defined(SS_REAL_TYPE) /* for tools only: runtime/tests/count_ops.cpp compiles the runtime
                            as C++ with a number type that counts operations */
typedef SS_REAL_TYPE ss_real;
#elif defined(SS_REAL_FLOAT)
typedef float ss_real;
#else
typedef double ss_real;
#endif

/* ---- linkage, names, attributes ---------------------------------------------------- */
#ifndef SSDEF
#ifdef SKIDSTEER_STATIC
#if defined(__GNUC__) || defined(__clang__)
#define SSDEF static __attribute__((unused))
#else
#define SSDEF static
#endif
#else
#define SSDEF extern
#endif
#endif

#ifndef SS_NODISCARD
#if defined(__cplusplus) && __cplusplus >= 201703L
#define SS_NODISCARD [[nodiscard]]
#elif defined(__STDC_VERSION__) && __STDC_VERSION__ > 201710L
#define SS_NODISCARD [[nodiscard]]
#elif defined(__GNUC__) || defined(__clang__)
#define SS_NODISCARD __attribute__((warn_unused_result))
#else
#define SS_NODISCARD
#endif
#endif

#ifdef SKIDSTEER_PREFIX
#define SS__PASTE2(a, b) a##b
#define SS__PASTE(a, b) SS__PASTE2(a, b)
#define SS__NAME(n) SS__PASTE(SKIDSTEER_PREFIX, n)
#define ss_map_twist SS__NAME(ss_map_twist)
#define ss_map_inverse SS__NAME(ss_map_inverse)
#define ss_map_inverse_ex SS__NAME(ss_map_inverse_ex)
#define ss_map_inverse_opt SS__NAME(ss_map_inverse_opt)
#define ss_pose_step SS__NAME(ss_pose_step)
#define ss_equivalent_twist SS__NAME(ss_equivalent_twist)
#define ss_equivalent_inverse SS__NAME(ss_equivalent_inverse)
#define ss_map_check SS__NAME(ss_map_check)
#define ss_status_string SS__NAME(ss_status_string)
#define ss_adapt_config_default SS__NAME(ss_adapt_config_default)
#define ss_adapt_init SS__NAME(ss_adapt_init)
#define ss_adapt_update SS__NAME(ss_adapt_update)
#define ss_adapt_update_currents SS__NAME(ss_adapt_update_currents)
#define ss_adapt_b_eq SS__NAME(ss_adapt_b_eq)
#define ss_adapt_gain SS__NAME(ss_adapt_gain)
#endif

/* ---- limits of the inverse (inverse.py map_inverse: max_iter=50, 40 halvings) ------- */
#ifndef SS_INVERSE_MAX_ITER
#define SS_INVERSE_MAX_ITER 50 /* Newton steps */
#endif
#ifndef SS_INVERSE_MAX_HALVINGS
#define SS_INVERSE_MAX_HALVINGS 40 /* trial points of the line search of one step */
#endif
/* the most cell evaluations one call can make: 2 at the start, then the trials */
#define SS_INVERSE_MAX_EVALUATIONS (2 + SS_INVERSE_MAX_ITER * SS_INVERSE_MAX_HALVINGS)
/* double: stop when max(|dV_F|, |d yaw_rate| * half_track) <= 1e-12 m/s (Python's tol). */
#ifndef SS_INVERSE_TOL
#define SS_INVERSE_TOL 1e-12
#endif
/* float: the same residual <= SS_INVERSE_TOL_FLOAT * max(1, |lo|, |hi| of both axes) m/s,
 * 4 float epsilons of the grid's speed scale (a bilinear value in float carries an epsilon
 * or two of rounding, so Python's 1e-12 is out of reach). */
#ifndef SS_INVERSE_TOL_FLOAT
#define SS_INVERSE_TOL_FLOAT 4.76837158203125e-07f /* 4 * FLT_EPSILON */
#endif

#ifdef SS_REAL_FLOAT
#define SS_PI 3.14159274f /* the float nearest pi (above it) */
#else
#define SS_PI 3.141592653589793 /* the double nearest pi (below it) */
#endif

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ss_status {
    SS_OK = 0,
    SS_OUTSIDE = 1,
    SS_NOT_FINITE = 2,
    SS_INFEASIBLE = 3,
    SS_NO_CONVERGENCE = 4,
    SS_UNCONVERGED_CELL = 5,
    SS_BAD_ARGUMENT = 6
} ss_status;

typedef struct { ss_real V_F, V_S, yaw_rate; } ss_twist; /* m/s, m/s, rad/s (body frame) */

/* m, m, rad, REP 103. yaw_lo (rad): the heading's rounding that ss_pose_step carries to
 * the next step in float builds (compensated summation); always 0 in double. Set it to 0
 * whenever you set yaw ({x, y, yaw} initialisers do). */
typedef struct { ss_real x, y, yaw, yaw_lo; } ss_pose;

/* One axis of a regular grid: values lo, lo + step, ..., hi (n of them). */
typedef struct ss_axis {
    ss_real lo;   /* first grid value, m/s */
    ss_real hi;   /* last grid value, m/s (the stored value, not lo + (n-1) step) */
    ss_real step; /* (hi - lo) / (n - 1), m/s; any value > 0 (e.g. 1) when n == 1 */
    int n;        /* number of grid values, >= 1 (>= 2 for the inverse) */
} ss_axis;

/* The steady-state map f1, f2, f3 (MODEL.md section 3) on a regular (v_left, v_right) grid,
 * interpolated bilinearly. Tables are row-major [v1.n][v2.n]: the value at
 * (v1.lo + i v1.step, v2.lo + j v2.step) is at index i * v2.n + j. */
typedef struct ss_map {
    ss_axis v1;                     /* left side speed axis (rows), m/s */
    ss_axis v2;                     /* right side speed axis (columns), m/s */
    const ss_real *V_F;             /* f1: forward speed, m/s */
    const ss_real *V_S;             /* f2: lateral speed, m/s */
    const ss_real *yaw_rate;        /* f3: yaw rate, rad/s */
    const unsigned char *converged; /* 1 where the steady state converged, 0 where not;
                                       NULL if it converged everywhere. Values at 0 points
                                       are never read. */
    ss_real half_track; /* m: half the track of the map's robot (0.5 m for a map without
                           one); scales the inverse's yaw-rate residual to m/s */
    long n_points;      /* entries in each table (and the mask): must equal v1.n * v2.n,
                           which must not exceed LONG_MAX (checked without overflow) */
} ss_map;

/* Interpolated steady twist at side speeds (v_left, v_right): SteadyStateMap.twist.
 * Bilinear in the cell [i, i+1] x [j, j+1], i = clip(floor((v - lo)/step), 0, n - 2) (a
 * query on an inner grid line uses the cell above it; on the last line, the last cell).
 * A speed within tol of the grid (see SS_OUTSIDE) is clamped onto it.
 * Statuses: SS_OK, SS_BAD_ARGUMENT, SS_NOT_FINITE, SS_OUTSIDE, SS_UNCONVERGED_CELL (checked
 * in this order; SS_NOT_FINITE also for a result that overflowed; out untouched unless
 * SS_OK). Worst case: 86 flops and 4 calls of fabs; no loop. */
SS_NODISCARD SSDEF ss_status ss_map_twist(const ss_map *m, ss_real v_left, ss_real v_right,
                                          ss_twist *out);

/* Side speeds at which the map's interpolant gives forward speed V_F (m/s) and yaw rate
 * yaw_rate (rad/s): map_inverse of the Python package (damped Newton on the bilinear
 * interpolant, its exact derivative in the current cell), with the same start (the map's
 * own equivalent drive at its largest spin-in-place point, b_eq = 2 s / f3(-s, s),
 * s = min(v2.hi, -v1.lo, -v2.lo, v1.hi)), the same limits (SS_INVERSE_MAX_ITER Newton
 * steps, SS_INVERSE_MAX_HALVINGS trial points each, acceptance res_new <= (1 - 1e-4 alpha)
 * res, and here also res_new < res: a step without descent is never taken, even where
 * 1 - 1e-4 alpha rounds to 1) and tolerance (SS_INVERSE_TOL; SS_INVERSE_TOL_FLOAT in
 * float). The iterates are clipped to the grid: no extrapolation. The lateral speed that
 * comes with the answer is ss_map_twist(m, *v_left, *v_right, &tw).V_S.
 * Statuses: SS_OK, SS_BAD_ARGUMENT, SS_NOT_FINITE (also: the interpolant at the start is
 * not finite), SS_UNCONVERGED_CELL (the start lies in a cell with a non-converged point),
 * SS_INFEASIBLE, SS_NO_CONVERGENCE (see above); the outputs are written only on SS_OK.
 * Worst case (the default limits): 173,016 flops and 4,056 calls of fabs (in float 5
 * flops and 4 fabs more): a start of 210 flops (one ss_map_twist and one cell evaluation
 * of 68 flops), then at most 50 Newton steps of 16 flops, each with at most 40 trial
 * points of at most 86 flops (a cell evaluation and the descent test), and 6 to end. With
 * a budget of E evaluations (ss_map_inverse_opt): at most 102 E + 28 flops (+5 in float).
 * Measured by a fuzzer (runtime/tests/count_ops.cpp: 200,000 seeded random requests on the
 * real U.T.A.R. map: reachable ones, ones beyond its grid by up to 0.5 m/s, and ones
 * anywhere in 1.5 times its range; half of them warm-started, from random points and from
 * the corner opposite the request): the worst, an over-range request warm-started inside
 * the grid, took 160,200 flops (1,875 cell evaluations) in double, as Python's map_inverse
 * would, and 41,885 flops (483) in float; every solved request at most 511 flops (5
 * evaluations; 3.96 on average) in double, 415 (4) in float. A budget of 12 evaluations
 * (at most 1,252 flops) solved every one of those reachable requests: use a budget in a
 * real-time loop. */
SS_NODISCARD SSDEF ss_status ss_map_inverse(const ss_map *m, ss_real V_F, ss_real yaw_rate,
                                            ss_real *v_left, ss_real *v_right);

/* What the inverse reports about its iteration. */
typedef struct ss_inverse_info {
    int iterations;   /* Newton steps taken (<= SS_INVERSE_MAX_ITER) */
    int evaluations;  /* cell evaluations (<= SS_INVERSE_MAX_EVALUATIONS, <= the budget) */
    ss_real residual; /* final max(|dV_F|, |d yaw_rate| * half_track), m/s; -1 if none */
    int budget_hit;   /* 1 if the call stopped because its evaluation budget ran out */
} ss_inverse_info;

/* Options of one inverse call. Zero-initialise ({0}) for the defaults. */
typedef struct ss_inverse_options {
    const ss_real *guess; /* NULL: the default start; else {v_left, v_right} (m/s), e.g.
                             the previous control step's answer (Python's guess=) */
    int max_evaluations;  /* the call's budget of cell evaluations, the start's included
                             (the start's one or two always run); 0: no budget beyond the
                             limits (SS_INVERSE_MAX_EVALUATIONS); < 0: SS_BAD_ARGUMENT */
} ss_inverse_options;

/* ss_map_inverse with options (NULL: the defaults) and an optional info (NULL: not
 * reported; else always written, also on failure). A non-finite guess is SS_NOT_FINITE.
 * When the budget stops the iteration before the tolerance is reached the status is
 * SS_NO_CONVERGENCE and info->budget_hit is 1. Worst case as ss_map_inverse; with a guess
 * the start costs 105 flops instead of 202. */
SS_NODISCARD SSDEF ss_status ss_map_inverse_opt(const ss_map *m, ss_real V_F,
                                                ss_real yaw_rate,
                                                const ss_inverse_options *opt,
                                                ss_real *v_left, ss_real *v_right,
                                                ss_inverse_info *info);

/* ss_map_inverse_opt with only a guess (NULL: the default start) and no budget. */
SS_NODISCARD SSDEF ss_status ss_map_inverse_ex(const ss_map *m, ss_real V_F,
                                               ss_real yaw_rate, const ss_real guess[2],
                                               ss_real *v_left, ss_real *v_right,
                                               ss_inverse_info *info);

/* Hold twist for dt seconds from pose: the exact arc (integrate_twist of the Python
 * package). With theta = yaw_rate dt, the body-frame displacement is
 *   dt (V_F sin(theta)/theta - V_S (1 - cos theta)/theta,
 *       V_F (1 - cos theta)/theta + V_S sin(theta)/theta),
 * rotated by the pose's yaw; then yaw += theta, wrapped into (-SS_PI, SS_PI] (the wrap
 * subtracts 2 pi in two parts, Cody-Waite, so that it adds one rounding, not 2 pi's
 * representation error). In float the heading's rounding is carried in pose->yaw_lo
 * (compensated summation), so that the heading does not drift over hours. For
 * |theta| < 1e-4 (1e-2 in float) both ratios use their Taylor series (exact at theta = 0:
 * a straight line; the dropped term is below 1e-18, 1e-10 in float).
 * Statuses: SS_OK, SS_BAD_ARGUMENT (a NULL pointer), SS_NOT_FINITE (a non-finite input,
 * |yaw + theta| >= 1e9 rad, or a non-finite result); the pose is untouched unless SS_OK.
 * Worst case: 66 flops (75 in float), 4 calls of sin/cos (2 for a small angle) and 2 of
 * fabs; no loop. */
SS_NODISCARD SSDEF ss_status ss_pose_step(ss_pose *pose, const ss_twist *twist, ss_real dt);

/* The equivalent differential drive with constant chi (MODEL.md eq. 3.2, the calibration's
 * "equivalent" fit): V_F = forward_gain (v_left + v_right) / 2, V_S = 0,
 * yaw_rate = (v_right - v_left) / b_eq. b_eq in m (> 0), forward_gain dimensionless (> 0;
 * 1 for the prediction from a robot's dimensions).
 * Statuses: SS_OK, SS_BAD_ARGUMENT (b_eq or forward_gain not finite or not > 0, NULL out),
 * SS_NOT_FINITE. Worst case: 19 flops; no loop. */
SS_NODISCARD SSDEF ss_status ss_equivalent_twist(ss_real b_eq, ss_real forward_gain,
                                                 ss_real v_left, ss_real v_right,
                                                 ss_twist *out);

/* Its inverse: v_left = V_F / forward_gain - b_eq yaw_rate / 2, v_right = V_F / forward_gain
 * + b_eq yaw_rate / 2 (m/s), for V_F in m/s and yaw_rate in rad/s. The lateral speed is 0.
 * Statuses as ss_equivalent_twist. Worst case: 19 flops; no loop. */
SS_NODISCARD SSDEF ss_status ss_equivalent_inverse(ss_real b_eq, ss_real forward_gain,
                                                   ss_real V_F, ss_real yaw_rate,
                                                   ss_real *v_left, ss_real *v_right);

/* Check a map once (e.g. at start-up): the axes and pointers as above, n_points equal to
 * v1.n * v2.n (compared without overflow), each axis's span hi - lo finite, the step
 * consistent with lo, hi and n (to 1e-6 of the span), and every value at a converged
 * point finite and within +-SS_REAL_MAX/4 (so that interpolation cannot overflow).
 * Statuses: SS_OK, SS_BAD_ARGUMENT, SS_NOT_FINITE (a table value). Worst case:
 * 33 + 3 n1 n2 flops and 2 + 3 n1 n2 calls of fabs (one loop over the n1 n2 points). */
SS_NODISCARD SSDEF ss_status ss_map_check(const ss_map *m);

/* A short English description of a status (a static string; "unknown status" for a value
 * that is none of the above). No flops. */
SSDEF const char *ss_status_string(ss_status s);

/* ==== Online adaptation ==================================================================
 * Recursive estimates of k = 1/b_eq (1/m; b_eq the equivalent track, m) and of the
 * forward gain g (V_F over the mean side speed), from side speeds (encoders) and the yaw
 * rate (a gyro), and, when known, the forward speed: two scalar Kalman filters with
 * random-walk process noise, and a monitor of the normalised innovations that says when
 * the calibration no longer holds (the ground changed). The algorithm is fixed by the
 * project's ONLINE spec, shared with the Python ss.OnlineCalibrator (the same operations
 * in the same order; doc/runtime.md "Online adaptation"). Fixed cost, no allocation: the
 * state is a struct of the caller's. */
typedef struct ss_adapt_config {
    ss_real b_prior;          /* m (> 0): prior equivalent track (prediction or batch fit) */
    ss_real b_prior_sigma;    /* m (> 0): its 1-sigma */
    ss_real gain_prior;       /* 1 (> 0): prior forward gain */
    ss_real gain_prior_sigma; /* 1 (> 0): its 1-sigma */
    ss_real q_k;              /* 1/(m^2 s) (>= 0): random-walk variance rate of k */
    ss_real q_g;              /* 1/s (>= 0): random-walk variance rate of g */
    ss_real sigma_r;          /* rad/s (> 0): yaw-rate measurement + model noise per update */
    ss_real sigma_v;          /* m/s (> 0): forward-speed measurement + model noise */
    ss_real dv_min;           /* m/s (>= 0): |v_r - v_l| below it: no yaw update */
    ss_real v_min;            /* m/s (>= 0): |(v_l + v_r)/2| below it: no gain update */
    ss_real tau;              /* s (> 0): time constant of the monitor's average */
    ss_real nis_threshold;    /* 1 (> 0): monitor level above which calibration fails */
    /* the turning-resistance monitor (motor currents; ss_adapt_update_currents) */
    ss_real current_base;     /* A (>= 0): reference |i_l| + |i_r| driving straight */
    ss_real current_per_dv;   /* A/(m/s) (>= 0): reference turning current per |v_r - v_l|;
                                 0: the monitor is off */
    ss_real current_yaw_min;  /* rad/s (>= 0): only updates turning at least this fast */
    ss_real steady_tol;       /* m/s (>= 0): v_r - v_l steady while within this ... */
    ss_real steady_time;      /* s (>= 0): ... for at least this long */
    ss_real current_drift;    /* 1 (> 0, < 1): CUSUM drift */
    ss_real current_threshold; /* s (> 0): CUSUM level above which the ground changed */
} ss_adapt_config;

#define SS_ADAPT_FLAG_YAW 1     /* m_r > nis_threshold: the yaw response */
#define SS_ADAPT_FLAG_FORWARD 2 /* m_v > nis_threshold: the forward speed */
#define SS_ADAPT_FLAG_TURNING 4 /* c_i > current_threshold: the turning resistance */

typedef struct ss_adapt_state {
    ss_real k, P_k;  /* 1/m, 1/m^2: estimate of 1/b_eq and its variance */
    ss_real g, P_g;  /* 1, 1: forward gain and its variance */
    ss_real m_r;     /* 1: the yaw-rate monitor (average normalised innovation squared) */
    ss_real m_v;     /* 1: the forward-speed monitor */
    ss_real t;       /* s: time adapted (sum of dt) */
    long n;          /* updates accepted */
    int holds;       /* 1 while no monitor is over its threshold (flags == 0) */
    ss_real c_i;     /* s: the turning-resistance CUSUM */
    ss_real dv_hold; /* m/s: v_r - v_l when it last moved by more than steady_tol */
    ss_real t_hold;  /* s: how long it has stayed within steady_tol of dv_hold */
    int flags;       /* SS_ADAPT_FLAG_* of the monitors over their thresholds */
} ss_adapt_state;

/* Default settings. b_prior and b_prior_sigma are NaN: set them (from the robot's
 * equivalent drive, NAME_B_EQ, or a fit) before ss_adapt_init, which refuses NaN. The
 * others as Python's ss.DEFAULT_ONLINE_CONFIG: gain_prior 1, gain_prior_sigma 0.2,
 * q_k 1e-6 1/(m^2 s), q_g 1e-6 1/s, sigma_r 0.04 rad/s, sigma_v 0.05 m/s, dv_min 0.05 m/s,
 * v_min 0.05 m/s, tau 5 s, nis_threshold 4.5; current_base 0 A, current_per_dv 0 (the current monitor off),
 * current_yaw_min 0.05 rad/s, steady_tol 0.05 m/s, steady_time 0.5 s, current_drift 0.5,
 * current_threshold 2 s. No flops. */
SSDEF ss_adapt_config ss_adapt_config_default(void);

/* Validate cfg (every field finite; > 0 or >= 0 as marked) and start the state from the
 * priors: k = 1/b_prior, P_k = (b_prior_sigma / b_prior^2)^2, g = gain_prior,
 * P_g = gain_prior_sigma^2, m_r = m_v = 1, t = 0, n = 0, c_i = dv_hold = t_hold = 0,
 * flags = YAW | FORWARD if nis_threshold < 1 else 0, holds = (flags == 0).
 * Statuses: SS_OK, SS_BAD_ARGUMENT (NULL, a bad setting; state untouched).
 * Worst case: 71 flops. */
SS_NODISCARD SSDEF ss_status ss_adapt_init(ss_adapt_state *state, const ss_adapt_config *cfg);

/* One update from side speeds v_left, v_right (m/s), the measured yaw rate (rad/s) over
 * dt (s, > 0) and, if known, the forward speed v_x (m/s; NaN: none). Steps 1 to 4 of the
 * spec: the random walk, the yaw-rate update where |v_right - v_left| >= dv_min, the gain
 * update where v_x is given and |mean side speed| >= v_min, the monitors (averaged with
 * a = min(dt/tau, 1)) and holds.
 * Statuses: SS_OK, SS_BAD_ARGUMENT (NULL, a bad setting in cfg, dt <= 0), SS_NOT_FINITE
 * (v_left, v_right, yaw_rate or dt not finite, v_x +-inf, or a state that would not be
 * finite); the state is untouched unless SS_OK. It is ss_adapt_update_currents with
 * i_left = i_right = NaN. Worst case: 147 flops, 3 fabs; no loop. */
SS_NODISCARD SSDEF ss_status ss_adapt_update(ss_adapt_state *state,
                                             const ss_adapt_config *cfg, ss_real v_left,
                                             ss_real v_right, ss_real yaw_rate, ss_real dt,
                                             ss_real v_x);

/* ss_adapt_update plus the motor currents i_left, i_right (A per side; their magnitudes
 * are used; NaN: none) for the turning-resistance monitor (spec steps 1 and 2): dv_hold and
 * t_hold follow v_r - v_l; where currents are given, current_per_dv > 0, |v_r - v_l| >=
 * dv_min, |yaw_rate| >= current_yaw_min and t_hold >= steady_time:
 * x = clip((|i_l| + |i_r| - current_base) / (current_per_dv |v_r - v_l|), 0, 1),
 * c_i = max(0, c_i + dt (current_drift - x)). flags and holds then count c_i >
 * current_threshold too. Statuses as ss_adapt_update, and SS_NOT_FINITE for i_left or
 * i_right +-inf. Worst case: 166 flops, 6 fabs; no loop. */
SS_NODISCARD SSDEF ss_status ss_adapt_update_currents(ss_adapt_state *state,
                                                      const ss_adapt_config *cfg,
                                                      ss_real v_left, ss_real v_right,
                                                      ss_real yaw_rate, ss_real dt,
                                                      ss_real v_x, ss_real i_left,
                                                      ss_real i_right);

/* The equivalent track b_eq = 1/k (m) and its 1-sigma sqrt(P_k)/k^2 (m); either output
 * may be NULL. Statuses: SS_OK, SS_BAD_ARGUMENT (NULL state), SS_NOT_FINITE (k = 0 or a
 * result that is not finite). Worst case: 11 flops, 1 sqrt. */
SS_NODISCARD SSDEF ss_status ss_adapt_b_eq(const ss_adapt_state *state, ss_real *b_eq,
                                           ss_real *sigma_b);

/* The forward gain g and its 1-sigma sqrt(P_g); either output may be NULL. Statuses:
 * SS_OK, SS_BAD_ARGUMENT (NULL state), SS_NOT_FINITE. Worst case: 5 flops, 1 sqrt. */
SS_NODISCARD SSDEF ss_status ss_adapt_gain(const ss_adapt_state *state, ss_real *gain,
                                           ss_real *sigma_gain);

#ifdef __cplusplus
}
#endif

#endif /* SKIDSTEER_H */

/* ======================================================================================
 * Implementation
 * ====================================================================================== */
#if defined(SKIDSTEER_IMPLEMENTATION) && !defined(SKIDSTEER_IMPLEMENTATION_DONE)
#define SKIDSTEER_IMPLEMENTATION_DONE

#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)
#error "skidsteer.h: the implementation needs IEEE NaN/inf semantics: compile this file without -ffast-math / -ffinite-math-only (callers may use them)"
#endif

/* Every function mirrors a Python function of the skidsteer package operation by operation
 * (the same operations in the same order), so that in double precision the results agree
 * with Python to the last bits:
 *   ss_map_twist     SteadyStateMap.twist / _twist_scalar / _cell_scalar  (qkmap.py)
 *   ss_map_inverse   map_inverse / _bilinear_with_gradient                 (inverse.py)
 *   ss_pose_step     integrate_twist / _arc                                (kinematics.py)
 *   ss_equivalent_*  the equivalent fit's model (calibrate.py model_twist) and
 *                    DiffDrive(b_eq).inverse(V_F / forward_gain, yaw_rate)
 *   ss_adapt_*       the ONLINE spec (ss.OnlineCalibrator)
 */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>

#ifdef SS_REAL_FLOAT
#define SS__SIN sinf
#define SS__COS cosf
#define SS__FABS fabsf
#define SS__SQRT sqrtf
/* |theta| below which sin(t)/t and (1 - cos t)/t use their Taylor series: the first
 * dropped term, t^4/120, is then below 1e-10 (float eps is 1.2e-7). */
#define SS__SMALL_ANGLE ((ss_real)1e-2)
/* map_inverse's |det| > 1e-300 test: 1e-300 is 0 in float, so the smallest normal float. */
#define SS__TINY_DET ((ss_real)FLT_MIN)
#define SS__BIG ((ss_real)(FLT_MAX / 4))
/* 2 pi = SS__2PI_HI + SS__2PI_LO, HI with 8 significant bits (k HI exact for |k| < 2^16) */
#define SS__2PI_HI 6.28125f
#define SS__2PI_LO 1.93530717958647692e-3f
#else
#define SS__SIN sin
#define SS__COS cos
#define SS__FABS fabs
#define SS__SQRT sqrt
/* t^4/120 < 1e-18 below 1e-4 (double eps is 2.2e-16). */
#define SS__SMALL_ANGLE ((ss_real)1e-4)
#define SS__TINY_DET ((ss_real)1e-300)
#define SS__BIG ((ss_real)(DBL_MAX / 4))
/* HI with 27 significant bits (k HI exact for |k| < 2^26) */
#define SS__2PI_HI 6.283185303211212
#define SS__2PI_LO 3.968374318722162e-09
#endif
#define SS__INV_2PI ((ss_real)0.15915494309189535)
#define SS__YAW_MAX ((ss_real)1e9)

#define SS__R(x) ((ss_real)(x))

/* x is neither NaN nor +-inf (x - x is NaN exactly then). The #error above guarantees
 * IEEE semantics for this test. */
static int ss__finite(ss_real x)
{
    ss_real d = x - x;
    return d == d;
}

static ss_real ss__max(ss_real a, ss_real b) { return a >= b ? a : b; }

static int ss__axis_ok(const ss_axis *a)
{
    if (a->n < 1 || !ss__finite(a->lo) || !ss__finite(a->hi) || !ss__finite(a->step))
        return 0;
    if (!(a->step > 0) || a->lo > a->hi)
        return 0;
    return a->n > 1 || a->lo == a->hi;
}

static int ss__map_ok(const ss_map *m)
{
    if (m == NULL || m->V_F == NULL || m->V_S == NULL || m->yaw_rate == NULL
        || !ss__axis_ok(&m->v1) || !ss__axis_ok(&m->v2) || !ss__finite(m->half_track)
        || !(m->half_track > 0))
        return 0;
    /* n_points == v1.n * v2.n, without computing a product that could overflow */
    if ((long)m->v1.n > LONG_MAX / (long)m->v2.n)
        return 0;
    return m->n_points == (long)m->v1.n * (long)m->v2.n;
}

/* clip(floor(p), 0, n - 2) for n >= 2 and p that is not NaN (np.floor + np.clip). */
static int ss__floor_clip(ss_real p, int n)
{
    if (!(p > 0))
        return 0;
    if (p >= (ss_real)(n - 2))
        return n - 2;
    return (int)p; /* 0 < p < n - 2: truncation is floor */
}

/* SteadyStateMap._cell_scalar with bounds="error": the bound check with its tolerance,
 * the clamp onto the grid, the cell index and the fraction within the cell. */
static ss_status ss__locate(const ss_axis *a, ss_real q, int *i, ss_real *f)
{
    ss_real lo = a->lo, hi = a->hi, tol, big, pos;
    big = ss__max(ss__max(SS__R(1), SS__FABS(lo)), SS__FABS(hi));
    tol = SS__R(1e-9) * big;
    if (q < lo - tol || q > hi + tol)
        return SS_OUTSIDE;
    q = q < lo ? lo : (q > hi ? hi : q);
    if (a->n == 1) {
        *i = 0;
        *f = 0;
        return SS_OK;
    }
    pos = (q - lo) / a->step;
    *i = ss__floor_clip(pos, a->n);
    *f = pos - (ss_real)*i;
    return SS_OK;
}

static int ss__cell_converged(const ss_map *m, long k00, long k01, long k10, long k11)
{
    const unsigned char *c = m->converged;
    return c == NULL || (c[k00] && c[k01] && c[k10] && c[k11]);
}

SSDEF ss_status ss_map_twist(const ss_map *m, ss_real v_left, ss_real v_right, ss_twist *out)
{
    int i, j, i1, j1;
    long n2, k00, k01, k10, k11;
    ss_real fi, fj, w00, w01, w10, w11, vf, vs, r;
    ss_status st;
    if (!ss__map_ok(m) || out == NULL)
        return SS_BAD_ARGUMENT;
    if (!ss__finite(v_left) || !ss__finite(v_right))
        return SS_NOT_FINITE;
    st = ss__locate(&m->v1, v_left, &i, &fi);
    if (st != SS_OK)
        return st;
    st = ss__locate(&m->v2, v_right, &j, &fj);
    if (st != SS_OK)
        return st;
    i1 = i + 1 < m->v1.n ? i + 1 : m->v1.n - 1;
    j1 = j + 1 < m->v2.n ? j + 1 : m->v2.n - 1;
    n2 = m->v2.n;
    k00 = i * n2 + j;
    k01 = i * n2 + j1;
    k10 = i1 * n2 + j;
    k11 = i1 * n2 + j1;
    if (!ss__cell_converged(m, k00, k01, k10, k11))
        return SS_UNCONVERGED_CELL;
    w00 = (1 - fi) * (1 - fj);
    w01 = (1 - fi) * fj;
    w10 = fi * (1 - fj);
    w11 = fi * fj;
    vf = w00 * m->V_F[k00] + w01 * m->V_F[k01] + w10 * m->V_F[k10] + w11 * m->V_F[k11];
    vs = w00 * m->V_S[k00] + w01 * m->V_S[k01] + w10 * m->V_S[k10] + w11 * m->V_S[k11];
    r = w00 * m->yaw_rate[k00] + w01 * m->yaw_rate[k01] + w10 * m->yaw_rate[k10]
        + w11 * m->yaw_rate[k11];
    if (!ss__finite(vf) || !ss__finite(vs) || !ss__finite(r))
        return SS_NOT_FINITE; /* a map beyond ss_map_check's limits overflowed */
    out->V_F = vf;
    out->V_S = vs;
    out->yaw_rate = r;
    return SS_OK;
}

/* ----- inverse ------------------------------------------------------------------------ */

/* V_F and yaw_rate of the interpolant at q (inside the grid) and their derivatives in the
 * cell (inverse.py _bilinear_with_gradient, for the two quantities the inverse needs).
 * ok is 0 where a corner of the cell did not converge (Python: the NaN stored there). */
typedef struct {
    ss_real F, Y;           /* V_F (m/s), yaw_rate (rad/s) */
    ss_real F1, F2, Y1, Y2; /* d/dv_left, d/dv_right */
    int ok;
} ss__eval;

static void ss__eval_at(const ss_map *m, ss_real q1, ss_real q2, ss__eval *e)
{
    ss_real s1 = m->v1.step, s2 = m->v2.step, p1, p2, fi, fj, a, b, c, d;
    long n2 = m->v2.n, k00, k01, k10, k11;
    int i, j;
    const ss_real *g;
    p1 = (q1 - m->v1.lo) / s1;
    p2 = (q2 - m->v2.lo) / s2;
    i = ss__floor_clip(p1, m->v1.n);
    j = ss__floor_clip(p2, m->v2.n);
    fi = p1 - (ss_real)i;
    fj = p2 - (ss_real)j;
    k00 = i * n2 + j;
    k01 = k00 + 1;
    k10 = k00 + n2;
    k11 = k10 + 1;
    e->ok = ss__cell_converged(m, k00, k01, k10, k11);
    if (!e->ok)
        return;
    g = m->V_F;
    a = g[k00], b = g[k01], c = g[k10], d = g[k11];
    e->F = (1 - fi) * (1 - fj) * a + (1 - fi) * fj * b + fi * (1 - fj) * c + fi * fj * d;
    e->F1 = ((1 - fj) * (c - a) + fj * (d - b)) / s1;
    e->F2 = ((1 - fi) * (b - a) + fi * (d - c)) / s2;
    g = m->yaw_rate;
    a = g[k00], b = g[k01], c = g[k10], d = g[k11];
    e->Y = (1 - fi) * (1 - fj) * a + (1 - fi) * fj * b + fi * (1 - fj) * c + fi * fj * d;
    e->Y1 = ((1 - fj) * (c - a) + fj * (d - b)) / s1;
    e->Y2 = ((1 - fi) * (b - a) + fi * (d - c)) / s2;
}

static ss_real ss__clip(ss_real x, ss_real lo, ss_real hi)
{
    /* np.clip(x, lo, hi) = min(max(x, lo), hi) for x that is not NaN */
    return x < lo ? lo : (x > hi ? hi : x);
}

SSDEF ss_status ss_map_inverse(const ss_map *m, ss_real V_F, ss_real yaw_rate,
                               ss_real *v_left, ss_real *v_right)
{
    return ss_map_inverse_opt(m, V_F, yaw_rate, NULL, v_left, v_right, NULL);
}

SSDEF ss_status ss_map_inverse_ex(const ss_map *m, ss_real V_F, ss_real yaw_rate,
                                  const ss_real guess[2], ss_real *v_left, ss_real *v_right,
                                  ss_inverse_info *info)
{
    ss_inverse_options opt;
    opt.guess = guess;
    opt.max_evaluations = 0;
    return ss_map_inverse_opt(m, V_F, yaw_rate, &opt, v_left, v_right, info);
}

SSDEF ss_status ss_map_inverse_opt(const ss_map *m, ss_real V_F, ss_real yaw_rate,
                                   const ss_inverse_options *opt, ss_real *v_left,
                                   ss_real *v_right, ss_inverse_info *info)
{
    ss_real ht, lo1, hi1, lo2, hi2, tol, q1, q2, R0, R1, res, b_eq, s;
    ss__eval e, et;
    int it, ls, iterations = 0, evaluations = 0, budget, budget_hit = 0, active, accepted,
                on_edge;
    const ss_real *guess = opt != NULL ? opt->guess : NULL;
    ss_status st;
    if (info != NULL) {
        info->iterations = 0;
        info->evaluations = 0;
        info->residual = SS__R(-1);
        info->budget_hit = 0;
    }
    if (!ss__map_ok(m) || v_left == NULL || v_right == NULL || m->v1.n < 2 || m->v2.n < 2
        || (opt != NULL && opt->max_evaluations < 0))
        return SS_BAD_ARGUMENT;
    budget = (opt == NULL || opt->max_evaluations == 0
              || opt->max_evaluations > SS_INVERSE_MAX_EVALUATIONS)
                 ? SS_INVERSE_MAX_EVALUATIONS
                 : opt->max_evaluations;
    if (!ss__finite(V_F) || !ss__finite(yaw_rate))
        return SS_NOT_FINITE;
    if (guess != NULL && (!ss__finite(guess[0]) || !ss__finite(guess[1])))
        return SS_NOT_FINITE;
    ht = m->half_track;
    lo1 = m->v1.lo, hi1 = m->v1.hi, lo2 = m->v2.lo, hi2 = m->v2.hi;
#ifdef SS_REAL_FLOAT
    tol = SS_INVERSE_TOL_FLOAT
          * ss__max(ss__max(SS__R(1), ss__max(SS__FABS(lo1), SS__FABS(hi1))),
                    ss__max(SS__FABS(lo2), SS__FABS(hi2)));
#else
    tol = SS_INVERSE_TOL;
#endif
    if (guess == NULL) {
        /* the map's own equivalent drive at its largest spin-in-place point */
        ss_twist tw;
        s = hi2;
        if (-lo1 < s) s = -lo1;
        if (-lo2 < s) s = -lo2;
        if (hi1 < s) s = hi1;
        b_eq = 2 * ht;
        if (s > 0) {
            st = ss_map_twist(m, -s, s, &tw);
            evaluations++;
            if (st == SS_OK && ss__finite(tw.yaw_rate) && tw.yaw_rate != 0)
                b_eq = 2 * s / tw.yaw_rate;
        }
        q1 = V_F - SS__R(0.5) * b_eq * yaw_rate;
        q2 = V_F + SS__R(0.5) * b_eq * yaw_rate;
    } else {
        q1 = guess[0];
        q2 = guess[1];
    }
    q1 = ss__clip(q1, lo1, hi1);
    q2 = ss__clip(q2, lo2, hi2);
    ss__eval_at(m, q1, q2, &e);
    evaluations++;
    if (!e.ok) {
        if (info != NULL) info->evaluations = evaluations;
        return SS_UNCONVERGED_CELL;
    }
    R0 = e.F - V_F;
    R1 = e.Y - yaw_rate;
    res = ss__max(SS__FABS(R0), SS__FABS(R1) * ht);
    if (!ss__finite(res)) {
        /* the interpolant overflowed (a map beyond ss_map_check's limits) */
        if (info != NULL) info->evaluations = evaluations;
        return SS_NOT_FINITE;
    }
    active = 1;
    for (it = 0; it < SS_INVERSE_MAX_ITER && active && res > tol; it++) {
        ss_real det, sd, d1, d2, alpha = 1;
        if (evaluations >= budget) {
            budget_hit = 1;
            break;
        }
        det = e.F1 * e.Y2 - e.F2 * e.Y1;
        iterations++;
        if (!(SS__FABS(det) > SS__TINY_DET)) {
            /* Python takes a zero step: its 40 trial points all equal q, none gives descent */
            active = 0;
            break;
        }
        sd = det;
        d1 = -(e.Y2 * R0 - e.F2 * R1) / sd;
        d2 = -(-e.Y1 * R0 + e.F1 * R1) / sd;
        accepted = 0;
        for (ls = 0; ls < SS_INVERSE_MAX_HALVINGS; ls++) {
            ss_real t1, t2;
            if (evaluations >= budget) {
                budget_hit = 1;
                break;
            }
            t1 = ss__clip(q1 + alpha * d1, lo1, hi1);
            t2 = ss__clip(q2 + alpha * d2, lo2, hi2);
            ss__eval_at(m, t1, t2, &et);
            evaluations++;
            if (et.ok) {
                ss_real T0 = et.F - V_F, T1 = et.Y - yaw_rate;
                ss_real rt = ss__max(SS__FABS(T0), SS__FABS(T1) * ht);
                /* Armijo on the max-norm (Python's test), and strict descent: in float
                 * 1 - 1e-4 alpha rounds to 1 once alpha <= 2^-12 */
                if (rt <= (1 - SS__R(1e-4) * alpha) * res && rt < res) {
                    q1 = t1, q2 = t2, R0 = T0, R1 = T1, res = rt, e = et;
                    accepted = 1;
                    break;
                }
            }
            alpha = SS__R(0.5) * alpha;
        }
        if (!accepted)
            active = 0; /* no descent along the Newton direction (or no budget): a stall */
        if (budget_hit)
            break;
    }
    if (info != NULL) {
        info->iterations = iterations;
        info->evaluations = evaluations;
        info->residual = res;
        info->budget_hit = budget_hit && !(res <= tol);
    }
    if (res <= tol) {
        *v_left = q1;
        *v_right = q2;
        return SS_OK;
    }
    if (budget_hit)
        return SS_NO_CONVERGENCE;
    on_edge = q1 <= lo1 || q1 >= hi1 || q2 <= lo2 || q2 >= hi2;
    return on_edge ? SS_INFEASIBLE : SS_NO_CONVERGENCE;
}

/* ----- odometry ----------------------------------------------------------------------- */

/* y - 2 pi k into (-SS_PI, SS_PI] for |y| < SS__YAW_MAX; *err gets the rounding of the
 * last subtraction (float: carried by the caller). */
static ss_real ss__wrap(ss_real y, ss_real *err)
{
    ss_real k, a, b, s, bb;
    *err = 0;
    if (!(y > SS_PI || y <= -SS_PI))
        return y;
    k = (ss_real)(long)(y * SS__INV_2PI + (y > 0 ? SS__R(0.5) : SS__R(-0.5)));
    a = y - k * SS__2PI_HI; /* exact (Sterbenz) */
    b = -(k * SS__2PI_LO);
    s = a + b;
    bb = s - a;
    *err = (a - (s - bb)) + (b - bb); /* a + b = s + err exactly (TwoSum) */
    if (s > SS_PI) {
        a = s - SS__2PI_HI;
        b = -SS__2PI_LO;
    } else if (s <= -SS_PI) {
        a = s + SS__2PI_HI;
        b = SS__2PI_LO;
    } else {
        return s;
    }
    s = a + b; /* the last correction's own rounding is below ulp(pi) and not carried */
    /* on the boundary the rounding can land on -SS_PI, or one ulp beyond SS_PI: the angle
     * is pi to within an ulp */
    if (s > SS_PI || s <= -SS_PI)
        s = SS_PI;
    return s;
}

SSDEF ss_status ss_pose_step(ss_pose *pose, const ss_twist *twist, ss_real dt)
{
    ss_real theta, a, b, h, sh, dx, dy, c, s, yaw, y, x1, y1;
    if (pose == NULL || twist == NULL)
        return SS_BAD_ARGUMENT;
    if (!ss__finite(twist->V_F) || !ss__finite(twist->V_S) || !ss__finite(twist->yaw_rate)
        || !ss__finite(dt) || !ss__finite(pose->x) || !ss__finite(pose->y)
        || !ss__finite(pose->yaw))
        return SS_NOT_FINITE;
    theta = twist->yaw_rate * dt;
    if (SS__FABS(theta) < SS__SMALL_ANGLE) {
        /* sin(t)/t = 1 - t^2/6 + ..., (1 - cos t)/t = t/2 - t^3/24 + ...; exact at t = 0 */
        ss_real t2 = theta * theta;
        a = 1 - t2 / 6;
        b = SS__R(0.5) * theta * (1 - t2 / 12);
    } else {
        h = SS__R(0.5) * theta;
        sh = SS__SIN(h) / h;
        a = SS__SIN(theta) / theta;          /* sin(theta)/theta */
        b = SS__R(0.5) * theta * (sh * sh);  /* (1 - cos(theta))/theta, no cancellation */
    }
    dx = dt * (twist->V_F * a - twist->V_S * b);
    dy = dt * (twist->V_F * b + twist->V_S * a);
    yaw = pose->yaw;
    c = SS__COS(yaw);
    s = SS__SIN(yaw);
    x1 = pose->x + c * dx - s * dy;
    y1 = pose->y + s * dx + c * dy;
#ifdef SS_REAL_FLOAT
    {
        /* compensated heading: (yaw + yaw_lo) + theta with TwoSum, the rounding carried */
        ss_real lo = pose->yaw_lo, t = theta + lo, bb, e1, e2;
        y = yaw + t;
        bb = y - yaw;
        e1 = (yaw - (y - bb)) + (t - bb);
        if (!(SS__FABS(y) < SS__YAW_MAX) || !ss__finite(x1) || !ss__finite(y1)
            || !ss__finite(e1))
            return SS_NOT_FINITE;
        y = ss__wrap(y, &e2);
        pose->yaw_lo = e1 + e2;
    }
#else
    y = yaw + theta;
    if (!(SS__FABS(y) < SS__YAW_MAX) || !ss__finite(x1) || !ss__finite(y1))
        return SS_NOT_FINITE;
    {
        ss_real err;
        y = ss__wrap(y, &err); /* double: plain summation, as Python; err not carried */
        pose->yaw_lo = 0;
    }
#endif
    pose->x = x1;
    pose->y = y1;
    pose->yaw = y;
    return SS_OK;
}

/* ----- equivalent differential drive -------------------------------------------------- */

static ss_status ss__equivalent_params(ss_real b_eq, ss_real forward_gain)
{
    if (!ss__finite(b_eq) || !ss__finite(forward_gain) || !(b_eq > 0) || !(forward_gain > 0))
        return SS_BAD_ARGUMENT;
    return SS_OK;
}

SSDEF ss_status ss_equivalent_twist(ss_real b_eq, ss_real forward_gain, ss_real v_left,
                                    ss_real v_right, ss_twist *out)
{
    ss_real vf, r;
    if (out == NULL || ss__equivalent_params(b_eq, forward_gain) != SS_OK)
        return SS_BAD_ARGUMENT;
    if (!ss__finite(v_left) || !ss__finite(v_right))
        return SS_NOT_FINITE;
    vf = forward_gain * (v_left + v_right) / 2;
    r = (v_right - v_left) / b_eq;
    if (!ss__finite(vf) || !ss__finite(r))
        return SS_NOT_FINITE; /* overflow */
    out->V_F = vf;
    out->V_S = 0;
    out->yaw_rate = r;
    return SS_OK;
}

SSDEF ss_status ss_equivalent_inverse(ss_real b_eq, ss_real forward_gain, ss_real V_F,
                                      ss_real yaw_rate, ss_real *v_left, ss_real *v_right)
{
    ss_real mean, half, l, r;
    if (v_left == NULL || v_right == NULL || ss__equivalent_params(b_eq, forward_gain) != SS_OK)
        return SS_BAD_ARGUMENT;
    if (!ss__finite(V_F) || !ss__finite(yaw_rate))
        return SS_NOT_FINITE;
    mean = V_F / forward_gain;
    half = SS__R(0.5) * b_eq * yaw_rate;
    l = mean - half;
    r = mean + half;
    if (!ss__finite(l) || !ss__finite(r))
        return SS_NOT_FINITE; /* overflow */
    *v_left = l;
    *v_right = r;
    return SS_OK;
}

/* ----- checks and names --------------------------------------------------------------- */

SSDEF ss_status ss_map_check(const ss_map *m)
{
    long k, n;
    ss_real span, expect;
    if (!ss__map_ok(m))
        return SS_BAD_ARGUMENT;
    span = m->v1.hi - m->v1.lo;
    if (!ss__finite(span))
        return SS_BAD_ARGUMENT; /* the span overflows: (q - lo) / step would too */
    /* the step must be the grid's: hi = lo + (n - 1) step up to rounding */
    if (m->v1.n > 1) {
        expect = m->v1.step * (ss_real)(m->v1.n - 1);
        if (SS__FABS(span - expect) > SS__R(1e-6) * span)
            return SS_BAD_ARGUMENT;
    }
    span = m->v2.hi - m->v2.lo;
    if (!ss__finite(span))
        return SS_BAD_ARGUMENT;
    if (m->v2.n > 1) {
        expect = m->v2.step * (ss_real)(m->v2.n - 1);
        if (SS__FABS(span - expect) > SS__R(1e-6) * span)
            return SS_BAD_ARGUMENT;
    }
    n = m->n_points; /* == v1.n * v2.n (ss__map_ok) */
    for (k = 0; k < n; k++) {
        if (m->converged != NULL && !m->converged[k])
            continue;
        /* finite and within +-MAX/4 (NaN fails the comparison) */
        if (!(SS__FABS(m->V_F[k]) <= SS__BIG) || !(SS__FABS(m->V_S[k]) <= SS__BIG)
            || !(SS__FABS(m->yaw_rate[k]) <= SS__BIG))
            return SS_NOT_FINITE;
    }
    return SS_OK;
}

SSDEF const char *ss_status_string(ss_status s)
{
    switch (s) {
    case SS_OK: return "ok";
    case SS_OUTSIDE: return "outside the map's grid (no extrapolation)";
    case SS_NOT_FINITE: return "an input or a result is NaN or infinite";
    case SS_INFEASIBLE: return "no side speeds within the grid give this twist";
    case SS_NO_CONVERGENCE: return "the inverse's Newton iteration stopped without converging";
    case SS_UNCONVERGED_CELL:
        return "the map cell has a grid point whose steady state did not converge";
    case SS_BAD_ARGUMENT: return "bad argument (NULL pointer, malformed map or parameter)";
    }
    return "unknown status";
}

/* ----- online adaptation (the ONLINE spec, step by step) ------------------------------ */

SSDEF ss_adapt_config ss_adapt_config_default(void)
{
    ss_adapt_config c;
    c.b_prior = (ss_real)NAN; /* must be set (C99 NAN: a constant, no FP exception) */
    c.b_prior_sigma = (ss_real)NAN;
    c.gain_prior = 1;
    /* the rest as Python's DEFAULT_ONLINE_CONFIG (calibration/online.py; doc/calibration.md) */
    c.gain_prior_sigma = SS__R(0.2);
    c.q_k = SS__R(1e-6);
    c.q_g = SS__R(1e-6);
    c.sigma_r = SS__R(0.04);
    c.sigma_v = SS__R(0.05);
    c.dv_min = SS__R(0.05);
    c.v_min = SS__R(0.05);
    c.tau = 5;
    c.nis_threshold = SS__R(4.5);
    c.current_base = 0;
    c.current_per_dv = 0;
    c.current_yaw_min = SS__R(0.05);
    c.steady_tol = SS__R(0.05);
    c.steady_time = SS__R(0.5);
    c.current_drift = SS__R(0.5);
    c.current_threshold = 2;
    return c;
}

static int ss__pos(ss_real x) { return ss__finite(x) && x > 0; }
static int ss__nonneg(ss_real x) { return ss__finite(x) && x >= 0; }

static int ss__adapt_config_ok(const ss_adapt_config *c)
{
    return c != NULL && ss__pos(c->b_prior) && ss__pos(c->b_prior_sigma)
           && ss__pos(c->gain_prior) && ss__pos(c->gain_prior_sigma) && ss__nonneg(c->q_k)
           && ss__nonneg(c->q_g) && ss__pos(c->sigma_r) && ss__pos(c->sigma_v)
           && ss__nonneg(c->dv_min) && ss__nonneg(c->v_min) && ss__pos(c->tau)
           && ss__pos(c->nis_threshold) && ss__nonneg(c->current_base)
           && ss__nonneg(c->current_per_dv) && ss__nonneg(c->current_yaw_min)
           && ss__nonneg(c->steady_tol) && ss__nonneg(c->steady_time)
           && ss__pos(c->current_drift) && c->current_drift < 1
           && ss__pos(c->current_threshold);
}

SSDEF ss_status ss_adapt_init(ss_adapt_state *state, const ss_adapt_config *cfg)
{
    ss_adapt_state s;
    ss_real sk;
    if (state == NULL || !ss__adapt_config_ok(cfg))
        return SS_BAD_ARGUMENT;
    s.k = 1 / cfg->b_prior;
    sk = cfg->b_prior_sigma / (cfg->b_prior * cfg->b_prior);
    s.P_k = sk * sk;
    s.g = cfg->gain_prior;
    s.P_g = cfg->gain_prior_sigma * cfg->gain_prior_sigma;
    s.m_r = 1;
    s.m_v = 1;
    s.t = 0;
    s.n = 0;
    s.c_i = 0;
    s.dv_hold = 0;
    s.t_hold = 0;
    s.flags = ((s.m_r <= cfg->nis_threshold) ? 0 : SS_ADAPT_FLAG_YAW)
              | ((s.m_v <= cfg->nis_threshold) ? 0 : SS_ADAPT_FLAG_FORWARD);
    s.holds = s.flags == 0;
    if (!ss__finite(s.k) || !ss__finite(s.P_k) || !ss__finite(s.P_g))
        return SS_BAD_ARGUMENT; /* a prior whose k or variance is not representable */
    *state = s;
    return SS_OK;
}

SSDEF ss_status ss_adapt_update(ss_adapt_state *state, const ss_adapt_config *cfg,
                                ss_real v_left, ss_real v_right, ss_real yaw_rate, ss_real dt,
                                ss_real v_x)
{
    return ss_adapt_update_currents(state, cfg, v_left, v_right, yaw_rate, dt, v_x,
                                    (ss_real)NAN, (ss_real)NAN);
}

SSDEF ss_status ss_adapt_update_currents(ss_adapt_state *state, const ss_adapt_config *cfg,
                                         ss_real v_left, ss_real v_right, ss_real yaw_rate,
                                         ss_real dt, ss_real v_x, ss_real i_left,
                                         ss_real i_right)
{
    ss_adapt_state s;
    ss_real a, dv, adv, vm, e, S, K, x;
    int has_vx, has_i;
    if (state == NULL || !ss__adapt_config_ok(cfg))
        return SS_BAD_ARGUMENT;
    /* 0. inputs */
    if (!ss__finite(v_left) || !ss__finite(v_right) || !ss__finite(yaw_rate)
        || !ss__finite(dt))
        return SS_NOT_FINITE;
    if (!(dt > 0))
        return SS_BAD_ARGUMENT;
    has_vx = v_x == v_x; /* NaN: no forward measurement */
    if (has_vx && !ss__finite(v_x))
        return SS_NOT_FINITE;
    has_i = i_left == i_left && i_right == i_right; /* NaN: no currents */
    if ((i_left == i_left && !ss__finite(i_left)) || (i_right == i_right && !ss__finite(i_right)))
        return SS_NOT_FINITE;
    s = *state;
    /* 1. random walk, time, count, averaging weight */
    s.P_k = s.P_k + cfg->q_k * dt;
    s.P_g = s.P_g + cfg->q_g * dt;
    s.t = s.t + dt;
    s.n = s.n + 1;
    a = dt / cfg->tau;
    if (a > 1)
        a = 1;
    dv = v_right - v_left;
    if (SS__FABS(dv - s.dv_hold) > cfg->steady_tol) {
        s.dv_hold = dv;
        s.t_hold = 0;
    } else {
        s.t_hold = s.t_hold + dt;
    }
    /* 2. yaw rate: k */
    adv = SS__FABS(dv);
    if (adv >= cfg->dv_min) {
        e = yaw_rate - s.k * dv;
        S = dv * dv * s.P_k + cfg->sigma_r * cfg->sigma_r;
        K = s.P_k * dv / S;
        s.k = s.k + K * e;
        s.P_k = (1 - K * dv) * s.P_k;
        s.m_r = s.m_r + a * (e * e / S - s.m_r);
    }
    /* 2b. turning resistance: the CUSUM c_i */
    if (has_i && cfg->current_per_dv > 0 && adv >= cfg->dv_min
        && SS__FABS(yaw_rate) >= cfg->current_yaw_min && s.t_hold >= cfg->steady_time) {
        x = (SS__FABS(i_left) + SS__FABS(i_right) - cfg->current_base)
            / (cfg->current_per_dv * adv);
        if (x < 0)
            x = 0;
        if (x > 1)
            x = 1;
        s.c_i = s.c_i + dt * (cfg->current_drift - x);
        if (s.c_i < 0)
            s.c_i = 0;
    }
    /* 3. forward speed: g */
    vm = SS__R(0.5) * (v_left + v_right);
    if (has_vx && SS__FABS(vm) >= cfg->v_min) {
        e = v_x - s.g * vm;
        S = vm * vm * s.P_g + cfg->sigma_v * cfg->sigma_v;
        K = s.P_g * vm / S;
        s.g = s.g + K * e;
        s.P_g = (1 - K * vm) * s.P_g;
        s.m_v = s.m_v + a * (e * e / S - s.m_v);
    }
    /* 4. the monitors' verdict */
    s.flags = ((s.m_r <= cfg->nis_threshold) ? 0 : SS_ADAPT_FLAG_YAW)
              | ((s.m_v <= cfg->nis_threshold) ? 0 : SS_ADAPT_FLAG_FORWARD)
              | ((s.c_i <= cfg->current_threshold) ? 0 : SS_ADAPT_FLAG_TURNING);
    s.holds = s.flags == 0;
    if (!ss__finite(s.k) || !ss__finite(s.P_k) || !ss__finite(s.g) || !ss__finite(s.P_g)
        || !ss__finite(s.m_r) || !ss__finite(s.m_v) || !ss__finite(s.t)
        || !ss__finite(s.c_i) || !ss__finite(s.dv_hold) || !ss__finite(s.t_hold))
        return SS_NOT_FINITE;
    *state = s;
    return SS_OK;
}

SSDEF ss_status ss_adapt_b_eq(const ss_adapt_state *state, ss_real *b_eq, ss_real *sigma_b)
{
    ss_real b, sb;
    if (state == NULL)
        return SS_BAD_ARGUMENT;
    if (!ss__finite(state->k) || !(state->P_k >= 0) || state->k == 0)
        return SS_NOT_FINITE;
    b = 1 / state->k;
    sb = SS__SQRT(state->P_k) / (state->k * state->k);
    if (!ss__finite(b) || !ss__finite(sb))
        return SS_NOT_FINITE;
    if (b_eq != NULL) *b_eq = b;
    if (sigma_b != NULL) *sigma_b = sb;
    return SS_OK;
}

SSDEF ss_status ss_adapt_gain(const ss_adapt_state *state, ss_real *gain, ss_real *sigma_gain)
{
    ss_real sg;
    if (state == NULL)
        return SS_BAD_ARGUMENT;
    if (!ss__finite(state->g) || !(state->P_g >= 0) || !ss__finite(state->P_g))
        return SS_NOT_FINITE;
    sg = SS__SQRT(state->P_g);
    if (gain != NULL) *gain = state->g;
    if (sigma_gain != NULL) *sigma_gain = sg;
    return SS_OK;
}

#endif /* SKIDSTEER_IMPLEMENTATION */
