// count_ops.cpp - counts the floating-point operations of the C runtime, to check the
// worst-case operation counts stated in skidsteer.h. Compiles skidsteer.c as C++ with
// ss_real = Flop, a double that counts every +, -, *, /, unary minus and comparison, and
// every call of fabs, sin and cos. Runs the functions over the double test vectors (DIR) and
// prints, per function, the largest count seen and the count per Newton step and per
// line-search trial of the inverse.
// Usage: count_ops DIR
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
long flops = 0, fabs_calls = 0, sin_calls = 0, cos_calls = 0;
}

struct Flop {
  double v;
  Flop() = default;
  Flop(double x) : v(x) {}  // NOLINT: implicit, as a double is
  explicit operator int() const { return static_cast<int>(v); }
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
// The counts skidsteer.h states (flops; fabs calls), from reading skidsteer.c; checked below.
constexpr long kTwist = 80, kTwistFabs = 4;              // ss_map_twist, any path
constexpr long kEval = 68;                               // one cell evaluation (inverse)
constexpr long kSetupDefault = 202, kSetupGuess = 105;   // inverse up to its first step
constexpr long kStep = 16, kTrial = 85, kFinal = 6;      // per Newton step, per trial, end
constexpr long kInverseWorst = kSetupDefault + 49 * (kStep + 39 * kTrial + (kTrial - 1)) +
                               (kStep + 40 * kTrial) + kFinal - 1;
constexpr long kInverseFabsWorst = 6 + 50 * (1 + 40 * 2);
constexpr long kPose = 26, kPoseTrig = 4, kEquivalent = 19;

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
void reset() { counting::flops = counting::fabs_calls = counting::sin_calls = counting::cos_calls = 0; }
}  // namespace

int main(int argc, char **argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DOUBLE_VECTOR_DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  std::string line;
  long twist_max = 0, n_twist = 0;
  {
    std::ifstream in(dir + "/twist.txt");
    while (std::getline(in, line)) {
      auto f = fields(line);
      ss_twist t;
      reset();
      ss_map_twist(find(f[0]), num(f[1]), num(f[2]), &t);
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
  long inv_max = 0, inv_max_evals = 0, n_inv = 0, utar_ok = 0, utar_sum = 0, utar_top = 0;
  long min_slack = 1L << 40;
  {
    std::ifstream in(dir + "/inverse.txt");
    while (std::getline(in, line)) {
      auto f = fields(line);
      const bool has_guess = std::atoi(f[3].c_str()) != 0;
      ss_real g[2] = {num(f[4]), num(f[5])};
      ss_real a, b;
      ss_inverse_info info;
      reset();
      ss_status st = ss_map_inverse_ex(find(f[0]), num(f[1]), num(f[2]), has_guess ? g : nullptr,
                                       &a, &b, &info);
      ++n_inv;
      // the bound for this call's path: setup, its steps, its trials, the end
      long trials = info.evaluations - 1 - (has_guess ? 0 : 1);
      long bound = (has_guess ? kSetupGuess : kSetupDefault) + kStep * info.iterations +
                   kTrial * (trials > 0 ? trials : 0) + kFinal;
      if (st == SS_OK || st == SS_INFEASIBLE || st == SS_NO_CONVERGENCE)
      {
        check(counting::flops <= bound, "ss_map_inverse (path bound)", counting::flops, bound);
        min_slack = std::min(min_slack, bound - counting::flops);
      }
      check(counting::flops <= kInverseWorst && counting::fabs_calls <= kInverseFabsWorst,
            "ss_map_inverse (worst case)", counting::flops, kInverseWorst);
      if (counting::flops > inv_max) inv_max = counting::flops, inv_max_evals = info.evaluations;
      if (f[0] == "utar" && st == SS_OK && !has_guess) {
        ++utar_ok;
        utar_sum += counting::flops;
        utar_top = std::max(utar_top, counting::flops);
      }
    }
  }
  long pose_max = 0;
  {
    std::ifstream in(dir + "/pose.txt");
    while (std::getline(in, line)) {
      auto f = fields(line);
      ss_pose p{num(f[0]), num(f[1]), num(f[2]), 0};
      ss_twist t{num(f[3]), num(f[4]), num(f[5])};
      reset();
      ss_pose_step(&p, &t, num(f[6]));
      pose_max = std::max(pose_max, counting::flops);
      check(counting::flops <= kPose && counting::sin_calls + counting::cos_calls <= kPoseTrig &&
                counting::fabs_calls == 1,
            "ss_pose_step", counting::flops, kPose);
    }
  }
  long eq_max = 0;
  {
    std::ifstream in(dir + "/equivalent.txt");
    while (std::getline(in, line)) {
      auto f = fields(line);
      ss_twist t;
      ss_real l, r;
      reset();
      if (f[0] == "inverse")
        ss_equivalent_inverse(num(f[1]), num(f[2]), num(f[3]), num(f[4]), &l, &r);
      else
        ss_equivalent_twist(num(f[1]), num(f[2]), num(f[3]), num(f[4]), &t);
      eq_max = std::max(eq_max, counting::flops);
      check(counting::flops <= kEquivalent, "ss_equivalent_*", counting::flops, kEquivalent);
    }
  }
  {
    reset();
    ss_map_check(&utar_map);
    long claim = 29 + 6 * utar_map.v1.n * utar_map.v2.n;
    check(counting::flops == claim, "ss_map_check", counting::flops, claim);
  }
  std::printf("ss_map_twist    at most %ld flops over %ld vectors (stated %ld)\n", twist_max,
              n_twist, kTwist);
  std::printf("ss_map_inverse  at most %ld flops (%ld cell evaluations) over %ld vectors; "
              "stated worst case %ld flops, %ld fabs\n",
              inv_max, inv_max_evals, n_inv, kInverseWorst, kInverseFabsWorst);
  std::printf("                the per-path bound is met with equality %s (least slack %ld)\n",
              min_slack == 0 ? "somewhere" : "nowhere", min_slack);
  if (utar_ok > 0)
    std::printf("                U.T.A.R. map, solved requests: mean %.0f, max %ld flops\n",
                static_cast<double>(utar_sum) / static_cast<double>(utar_ok), utar_top);
  std::printf("ss_pose_step    at most %ld flops (stated %ld)\n", pose_max, kPose);
  std::printf("ss_equivalent_* at most %ld flops (stated %ld)\n", eq_max, kEquivalent);
  std::printf("%ld passed, %ld failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
