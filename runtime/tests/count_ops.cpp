// count_ops.cpp - counts the floating-point operations of the C runtime, to check the
// worst-case operation counts stated in skidsteer.h. Compiles the runtime as C++ with
// ss_real = Flop, a double (a float with -DCOUNT_FLOAT, which also selects the runtime's
// float code, -DSS_REAL_FLOAT) that counts every +, -, *, /, unary minus and comparison,
// and every call of fabs, sin, cos and sqrt. Runs the functions over the test vectors (DIR,
// of the same precision) and a seeded fuzzer on the real U.T.A.R. map (random requests,
// reachable, beyond the grid by up to 0.5 m/s, and anywhere; half of them warm-started,
// from random points and from the corner opposite the answer's quadrant), and prints, per
// function, the largest count seen; fails if any count exceeds skidsteer.h's figure.
// Usage: count_ops DIR [FUZZ_REQUESTS]   (default 200000)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace counting {
long flops = 0, fabs_calls = 0, sin_calls = 0, cos_calls = 0, sqrt_calls = 0;
}

#ifdef COUNT_FLOAT
#define SS_REAL_FLOAT
typedef float flop_base;
#else
typedef double flop_base;
#endif

struct Flop {
  flop_base v;
  Flop() = default;
  Flop(double x) : v(static_cast<flop_base>(x)) {}  // NOLINT: implicit, as a double is
  explicit operator int() const { return static_cast<int>(v); }
  explicit operator long() const { return static_cast<long>(v); }
  explicit operator double() const { return static_cast<double>(v); }
};
#define FLOP_BIN(op)                                   \
  inline Flop operator op(Flop a, Flop b) {           \
    ++counting::flops;                                 \
    return Flop(a.v op b.v);                           \
  }
FLOP_BIN(+)
FLOP_BIN(-)
FLOP_BIN(*)
FLOP_BIN(/)
#define FLOP_CMP(op)                                   \
  inline bool operator op(Flop a, Flop b) {           \
    ++counting::flops;                                 \
    return a.v op b.v;                                 \
  }
FLOP_CMP(<)
FLOP_CMP(>)
FLOP_CMP(<=)
FLOP_CMP(>=)
FLOP_CMP(==)
FLOP_CMP(!=)
inline Flop operator-(Flop a) {
  ++counting::flops;
  return Flop(-a.v);
}
inline Flop fabs(Flop a) {
  ++counting::fabs_calls;
  return Flop(std::fabs(a.v));
}
inline Flop sin(Flop a) {
  ++counting::sin_calls;
  return Flop(std::sin(a.v));
}
inline Flop cos(Flop a) {
  ++counting::cos_calls;
  return Flop(std::cos(a.v));
}
inline Flop sqrt(Flop a) {
  ++counting::sqrt_calls;
  return Flop(std::sqrt(a.v));
}
// the float build's names (std::sin of a float is the float function)
inline Flop fabsf(Flop a) { return fabs(a); }
inline Flop sinf(Flop a) { return sin(a); }
inline Flop cosf(Flop a) { return cos(a); }
inline Flop sqrtf(Flop a) { return sqrt(a); }

#define SS_REAL_TYPE Flop
#include "skidsteer.c"         /* the runtime itself, found on -I (the package's runtime_c) */

/* one program, one file: each map's tables private to it */
#define FWD_MAP_STATIC
#define HOLES_MAP_STATIC
#define ROUGH_MAP_STATIC
#define ROW_MAP_STATIC
#define UTAR_MAP_STATIC
#define WARTHOG_MAP_STATIC
#include "utar_map.h"
#include "warthog_map.h"
#include "fwd_map.h"
#include "holes_map.h"
#include "rough_map.h"
#include "row_map.h"

namespace {
// The counts skidsteer.h states (flops; fabs calls), from reading the runtime; checked below.
#ifdef COUNT_FLOAT
constexpr long kFloatExtra = 5, kFloatFabs = 4;  // the float tolerance's scale
constexpr long kPose = 75;                       // + compensated heading (TwoSum, carry)
#else
constexpr long kFloatExtra = 0, kFloatFabs = 0;
constexpr long kPose = 66;
#endif
constexpr long kTwist = 86, kTwistFabs = 4;      // ss_map_twist, any path
constexpr long kEval = 68;                       // one cell evaluation (inverse)
constexpr long kSetupDefault = 210 + kFloatExtra, kSetupGuess = 107 + kFloatExtra;
constexpr long kStep = 16, kTrial = 86, kFinal = 6;  // per Newton step, per trial, end
// at most SS_INVERSE_MAX_ITER steps of at most SS_INVERSE_MAX_HALVINGS trials each
constexpr long kInverseWorst = kSetupDefault + SS_INVERSE_MAX_ITER * (kStep +
                               SS_INVERSE_MAX_HALVINGS * kTrial) + kFinal;
constexpr long kInverseFabsWorst = 6 + kFloatFabs + 50 * (1 + 40 * 2);
// a budget of E evaluations: at most 102 E + 28 flops (skidsteer.h)
constexpr long budget_bound(long E) { return 102 * E + 28 + kFloatExtra; }
constexpr long kPoseTrig = 4, kPoseFabs = 2, kEquivalent = 19;
constexpr long kAdaptInit = 71, kAdaptUpdate = 147, kAdaptBeq = 11, kAdaptGain = 5;
constexpr long kAdaptUpdateCurrents = 166;

long passed = 0, failed = 0;
void check(bool ok, const char *what, long got, long claim) {
  if (ok) {
    ++passed;
    return;
  }
  ++failed;
  std::fprintf(stderr, "FAIL %s: counted %ld, skidsteer.h says %ld\n", what, got, claim);
}

struct Named {
  const char *name;
  const ss_map *map;
};
const Named kMaps[] = {{"utar", &utar_map}, {"warthog", &warthog_map}, {"holes", &holes_map},
                       {"row", &row_map}, {"rough", &rough_map}, {"fwd", &fwd_map}};
const ss_map *find(const std::string &n) {
  for (const auto &m : kMaps)
    if (n == m.name) return m.map;
  return nullptr;
}
std::vector<std::string> fields(const std::string &line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  std::string f;
  while (in >> f) out.push_back(f);
  return out;
}
double num(const std::string &s) { return std::strtod(s.c_str(), nullptr); }
void reset() {
  counting::flops = counting::fabs_calls = counting::sin_calls = counting::cos_calls =
      counting::sqrt_calls = 0;
}

// a seeded generator (splitmix64), uniform in [lo, hi)
struct Rng {
  unsigned long long s;
  double next() {
    unsigned long long z = (s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * (1.0 / 9007199254740992.0);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * next(); }
};

struct InverseStats {
  long max_flops = 0, max_evals = 0, max_fabs = 0, n = 0, ok = 0, ok_max_flops = 0,
       ok_max_evals = 0, ok_sum_evals = 0;
  double worst_F = 0, worst_Y = 0, worst_g0 = 0, worst_g1 = 0;
  bool worst_guess = false;
};

// one counted inverse call, checked against the path bound and the worst case
ss_status counted_inverse(const ss_map *m, double F, double Y, const ss_real *guess,
                          int budget, InverseStats &st) {
  ss_real a, b;
  ss_inverse_info info;
  ss_inverse_options opt{guess, budget};
  reset();
  ss_status s = ss_map_inverse_opt(m, F, Y, &opt, &a, &b, &info);
  ++st.n;
  long trials = info.evaluations - 1 - (guess != nullptr ? 0 : 1);
  long bound = (guess != nullptr ? kSetupGuess : kSetupDefault) + kStep * info.iterations +
               kTrial * (trials > 0 ? trials : 0) + kFinal;
  if (s == SS_OK || s == SS_INFEASIBLE || s == SS_NO_CONVERGENCE)
    check(counting::flops <= bound, "ss_map_inverse (path bound)", counting::flops, bound);
  check(counting::flops <= kInverseWorst && counting::fabs_calls <= kInverseFabsWorst,
        "ss_map_inverse (worst case)", counting::flops, kInverseWorst);
  if (budget > 0)
    check(info.evaluations <= budget && counting::flops <= budget_bound(budget),
          "ss_map_inverse (budget)", counting::flops, budget_bound(budget));
  if (counting::flops > st.max_flops) {
    st.max_flops = counting::flops, st.max_evals = info.evaluations;
    st.worst_F = F, st.worst_Y = Y, st.worst_guess = guess != nullptr;
    if (guess != nullptr) st.worst_g0 = static_cast<double>(guess[0]), st.worst_g1 = static_cast<double>(guess[1]);
  }
  st.max_fabs = std::max(st.max_fabs, counting::fabs_calls);
  if (s == SS_OK) {
    ++st.ok;
    st.ok_sum_evals += info.evaluations;
    st.ok_max_flops = std::max(st.ok_max_flops, counting::flops);
    st.ok_max_evals = std::max(st.ok_max_evals, static_cast<long>(info.evaluations));
  }
  return s;
}
}  // namespace

int main(int argc, char **argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: %s VECTOR_DIR [FUZZ_REQUESTS]\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  const long n_fuzz = argc == 3 ? std::atol(argv[2]) : 200000;
  std::string line;
  long twist_max = 0, n_twist = 0;
  {
    std::ifstream in(dir + "/twist.txt");
    while (std::getline(in, line)) {
      auto f = fields(line);
      ss_twist t;
      reset();
      ss_status s = ss_map_twist(find(f[0]), num(f[1]), num(f[2]), &t);
      (void)s;
      ++n_twist;
      twist_max = std::max(twist_max, counting::flops);
      check(counting::flops <= kTwist && counting::fabs_calls <= kTwistFabs, "ss_map_twist",
            counting::flops, kTwist);
    }
  }
  {
    ss__eval e;
    reset();
    ss__eval_at(&utar_map, 0.123, -0.321, &e);
    check(counting::flops == kEval, "cell evaluation", counting::flops, kEval);
  }
  InverseStats vec;
  {
    std::ifstream in(dir + "/inverse.txt");
    while (std::getline(in, line)) {
      auto f = fields(line);
      const bool has_guess = std::atoi(f[3].c_str()) != 0;
      ss_real g[2] = {num(f[4]), num(f[5])};
      ss_status s = counted_inverse(find(f[0]), num(f[1]), num(f[2]), has_guess ? g : nullptr,
                                    0, vec);
      (void)s;
    }
  }
  // the fuzzer, on the real U.T.A.R. map (its grid -0.5..0.5 m/s on both axes)
  InverseStats fz, fz_budget;
  {
    Rng rng{20261217ULL};
    const ss_map *m = &utar_map;
    const double lo = static_cast<double>(m->v1.lo), hi = static_cast<double>(m->v1.hi);
    for (long k = 0; k < n_fuzz; ++k) {
      double F, Y;
      const int kind = static_cast<int>(k % 3);
      if (kind == 0) {  // reachable: the twist at a random grid point
        ss_twist t;
        if (ss_map_twist(m, rng.uniform(lo, hi), rng.uniform(lo, hi), &t) != SS_OK) continue;
        F = static_cast<double>(t.V_F), Y = static_cast<double>(t.yaw_rate);
      } else if (kind == 1) {  // beyond the grid by up to 0.5 m/s (in wheel speed)
        double vl = rng.uniform(0, 0.5) * (rng.next() < 0.5 ? -1 : 1);
        double vr = rng.uniform(-1, 1);
        vl += vl < 0 ? lo : hi;
        if (rng.next() < 0.5) std::swap(vl, vr);
        F = 0.5 * (vl + vr), Y = (vr - vl) / 0.8;
      } else {  // anywhere in 1.5 times the map's range
        F = rng.uniform(-0.75, 0.75), Y = rng.uniform(-1.9, 1.9);
      }
      ss_real g[2];
      const ss_real *guess = nullptr;
      const double pick = rng.next();
      if (pick < 0.25) {  // a random warm start
        g[0] = rng.uniform(lo, hi), g[1] = rng.uniform(lo, hi);
        guess = g;
      } else if (pick < 0.5) {  // the corner opposite the request's (the worst warm start)
        double el = F - 0.4 * Y, er = F + 0.4 * Y;
        g[0] = el >= 0 ? lo : hi, g[1] = er >= 0 ? lo : hi;
        guess = g;
      }
      ss_status s = counted_inverse(m, F, Y, guess, 0, fz);
      (void)s;
      s = counted_inverse(m, F, Y, guess, 12, fz_budget);  // the same under a budget of 12
      (void)s;
    }
  }
  long pose_max = 0, n_pose = 0;
  {
    std::ifstream in(dir + "/pose.txt");
    Rng rng{7ULL};
    auto one = [&](ss_pose p, ss_twist t, double dt) {
      reset();
      ss_status s = ss_pose_step(&p, &t, dt);
      (void)s;
      ++n_pose;
      pose_max = std::max(pose_max, counting::flops);
      check(counting::flops <= kPose && counting::sin_calls + counting::cos_calls <= kPoseTrig &&
                counting::fabs_calls <= kPoseFabs,
            "ss_pose_step", counting::flops, kPose);
    };
    while (std::getline(in, line)) {
      auto f = fields(line);
      one(ss_pose{num(f[0]), num(f[1]), num(f[2]), 0}, ss_twist{num(f[3]), num(f[4]), num(f[5])},
          num(f[6]));
    }
    for (int k = 0; k < 20000; ++k) {  // wrapped yaws near +-pi, small and large angles
      double yaw = rng.uniform(-3.1415926, 3.1415926);
      double r = (k % 2 ? 1e-3 : 1.0) * rng.uniform(-5, 5);
      one(ss_pose{rng.uniform(-1, 1), rng.uniform(-1, 1), yaw, 0},
          ss_twist{rng.uniform(-1, 1), rng.uniform(-0.1, 0.1), r}, 0.01 * (1 + k % 50));
    }
  }
  long eq_max = 0;
  {
    std::ifstream in(dir + "/equivalent.txt");
    while (std::getline(in, line)) {
      auto f = fields(line);
      ss_twist t;
      ss_real l, r;
      ss_status s;
      reset();
      if (f[0] == "inverse")
        s = ss_equivalent_inverse(num(f[1]), num(f[2]), num(f[3]), num(f[4]), &l, &r);
      else
        s = ss_equivalent_twist(num(f[1]), num(f[2]), num(f[3]), num(f[4]), &t);
      (void)s;
      eq_max = std::max(eq_max, counting::flops);
      check(counting::flops <= kEquivalent, "ss_equivalent_*", counting::flops, kEquivalent);
    }
  }
  long check_count = 0;
  {
    reset();
    ss_status s = ss_map_check(&utar_map);
    (void)s;
    check_count = counting::flops;
    long claim = 33 + 3 * utar_map.v1.n * utar_map.v2.n;
    check(counting::flops == claim, "ss_map_check", counting::flops, claim);
  }
  long ad_init = 0, ad_upd = 0, ad_cur = 0, ad_b = 0, ad_g = 0;
  {
    Rng rng{99ULL};
    ss_adapt_config cfg = ss_adapt_config_default();
    cfg.b_prior = 0.8, cfg.b_prior_sigma = 0.1;
    ss_adapt_state st;
    reset();
    ss_status s = ss_adapt_init(&st, &cfg);
    ad_init = counting::flops;
    check(s == SS_OK && counting::flops <= kAdaptInit, "ss_adapt_init", counting::flops, kAdaptInit);
    for (int k = 0; k < 5000; ++k) {
      double vl = rng.uniform(-1, 1), vr = rng.uniform(-1, 1);
      double vx = k % 3 == 0 ? std::nan("") : 0.5 * (vl + vr);
      reset();
      s = ss_adapt_update(&st, &cfg, vl, vr, (vr - vl) / 0.9, 0.01, vx);
      ad_upd = std::max(ad_upd, counting::flops);
      check(counting::flops <= kAdaptUpdate && counting::fabs_calls <= 3, "ss_adapt_update",
            counting::flops, kAdaptUpdate);
    }
    // with currents and the turning-resistance monitor on (every gate open or shut)
    cfg.current_base = 4, cfg.current_per_dv = 60, cfg.steady_tol = 0.3, cfg.steady_time = 0;
    for (int k = 0; k < 5000; ++k) {
      double vl = rng.uniform(-1, 1), vr = rng.uniform(-1, 1);
      double vx = k % 3 == 0 ? std::nan("") : 0.5 * (vl + vr);
      double il = k % 7 == 0 ? std::nan("") : rng.uniform(0, 40), ir = rng.uniform(-40, 40);
      reset();
      s = ss_adapt_update_currents(&st, &cfg, vl, vr, (vr - vl) / 0.9, 0.01, vx, il, ir);
      ad_cur = std::max(ad_cur, counting::flops);
      check(counting::flops <= kAdaptUpdateCurrents && counting::fabs_calls <= 6,
            "ss_adapt_update_currents", counting::flops, kAdaptUpdateCurrents);
    }
    ss_real b, sb, g, sg;
    reset();
    s = ss_adapt_b_eq(&st, &b, &sb);
    ad_b = counting::flops;
    check(counting::flops <= kAdaptBeq && counting::sqrt_calls == 1, "ss_adapt_b_eq",
          counting::flops, kAdaptBeq);
    reset();
    s = ss_adapt_gain(&st, &g, &sg);
    (void)s;
    ad_g = counting::flops;
    check(counting::flops <= kAdaptGain && counting::sqrt_calls == 1, "ss_adapt_gain",
          counting::flops, kAdaptGain);
  }
  const char *real = sizeof(flop_base) == 4 ? "float" : "double";
  std::printf("operation counts (%s build)\n", real);
  std::printf("ss_map_twist    at most %ld flops over %ld vectors (stated %ld)\n", twist_max,
              n_twist, kTwist);
  std::printf("ss_map_inverse  stated worst case %ld flops, %ld fabs; with a budget of E "
              "evaluations 102 E + %ld\n", kInverseWorst, kInverseFabsWorst, 28 + kFloatExtra);
  std::printf("  test vectors: %ld requests, at most %ld flops (%ld cell evaluations)\n", vec.n,
              vec.max_flops, vec.max_evals);
  std::printf("  fuzzer, U.T.A.R. map: %ld requests, at most %ld flops (%ld cell evaluations; "
              "V_F %.4f, yaw_rate %.4f, %s); solved ones (%ld): at most %ld flops (%ld "
              "evaluations), mean %.2f evaluations\n",
              fz.n, fz.max_flops, fz.max_evals, fz.worst_F, fz.worst_Y,
              fz.worst_guess ? "warm-started" : "default start", fz.ok, fz.ok_max_flops,
              fz.ok_max_evals, fz.ok > 0 ? static_cast<double>(fz.ok_sum_evals) / static_cast<double>(fz.ok) : 0.0);
  if (fz.worst_guess)
    std::printf("    (the worst's guess: %.4f, %.4f m/s)\n", fz.worst_g0, fz.worst_g1);
  // exactly, for runtime/m4_icount.sh
  std::printf("  worst request: %a %a %d %a %a\n", fz.worst_F, fz.worst_Y, fz.worst_guess ? 1 : 0,
              fz.worst_g0, fz.worst_g1);
  std::printf("  the same requests with a budget of 12 evaluations: at most %ld flops (bound "
              "%ld), %ld of %ld solved\n",
              fz_budget.max_flops, budget_bound(12), fz_budget.ok, fz_budget.n);
  std::printf("ss_pose_step    at most %ld flops over %ld steps (stated %ld)\n", pose_max, n_pose,
              kPose);
  std::printf("ss_equivalent_* at most %ld flops (stated %ld)\n", eq_max, kEquivalent);
  std::printf("ss_map_check    %ld flops on the 11 x 11 map (stated 33 + 3 n1 n2)\n", check_count);
  std::printf("ss_adapt_*      init %ld, update at most %ld (with currents %ld), b_eq %ld, gain "
              "%ld flops (stated %ld, %ld, %ld, %ld, %ld)\n", ad_init, ad_upd, ad_cur, ad_b, ad_g,
              kAdaptInit, kAdaptUpdate, kAdaptUpdateCurrents, kAdaptBeq, kAdaptGain);
  std::printf("%ld passed, %ld failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
