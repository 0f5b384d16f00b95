// test_wrapper.cpp - the C++17 wrapper (skidsteer.hpp) against the Python package's test
// vectors (runtime/tests/vectors.py): twist.txt, inverse.txt (no-guess and guess lines),
// equivalent.txt and the odometry runs through skidsteer::Odometry.
// Usage: test_wrapper DIR. Closing line "N passed, N failed"; exit 0 only if none failed.
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "skidsteer.hpp"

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

namespace {

using skidsteer::Status;

#ifdef SS_REAL_FLOAT
constexpr double kRel = 1e-5;
#else
constexpr double kRel = 1e-12;
#endif

long passed = 0, failed = 0;
int shown = 0;

void check(bool ok, const char *what, const std::string &line) {
  if (ok) {
    ++passed;
    return;
  }
  ++failed;
  if (shown++ < 20) std::fprintf(stderr, "FAIL %s: %s\n", what, line.c_str());
}

struct Named {
  const char *name;
  const ss_map *map;
};
const Named kMaps[] = {{"utar", &utar_map},
                       {"warthog", &warthog_map},
                       {"holes", &holes_map},
                       {"row", &row_map},
                       {"rough", &rough_map},
                       {"fwd", &fwd_map}};

std::optional<skidsteer::Map> find(const std::string &name) {
  for (const auto &n : kMaps)
    if (name == n.name) return skidsteer::Map(*n.map);
  return std::nullopt;
}

Status parse_status(const std::string &s) {
  static const char *names[] = {"SS_OK",           "SS_OUTSIDE",          "SS_NOT_FINITE",
                                "SS_INFEASIBLE",   "SS_NO_CONVERGENCE",   "SS_UNCONVERGED_CELL",
                                "SS_BAD_ARGUMENT"};
  for (int k = 0; k < 7; ++k)
    if (s == names[k]) return static_cast<Status>(k);
  return static_cast<Status>(-1);
}

std::vector<std::string> fields(const std::string &line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  std::string f;
  while (in >> f) out.push_back(f);
  return out;
}

double num(const std::string &s) { return std::strtod(s.c_str(), nullptr); }

// largest |value| of a quantity at converged points, for the float tolerance
double table_max(const ss_map &m, int q) {
  const ss_real *t = q == 0 ? m.V_F : (q == 1 ? m.V_S : m.yaw_rate);
  double best = 0;
  for (long k = 0; k < static_cast<long>(m.v1.n) * m.v2.n; ++k)
    if (m.converged == nullptr || m.converged[k]) best = std::fmax(best, std::fabs(t[k]));
  return best;
}

double tol_of(double p, double scale) {
#ifdef SS_REAL_FLOAT
  return kRel * std::fmax(std::fabs(p), scale);
#else
  (void)scale;
  return kRel * std::fmax(1.0, std::fabs(p));
#endif
}

long twist_file(const std::string &dir) {
  std::ifstream in(dir + "/twist.txt");
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    auto f = fields(line);
    auto map = f.size() == 7 ? find(f[0]) : std::nullopt;
    if (!map) {
      check(false, "twist: malformed line", line);
      continue;
    }
    ++n;
    auto r = map->twist(static_cast<ss_real>(num(f[1])), static_cast<ss_real>(num(f[2])));
    Status want = parse_status(f[3]);
    check(r.status == want, "twist status", line);
    auto opt = map->twist_opt(static_cast<ss_real>(num(f[1])), static_cast<ss_real>(num(f[2])));
    check(opt.has_value() == (want == Status::ok), "twist_opt", line);
    if (!r.ok() || want != Status::ok) continue;
    const double got[3] = {r.value.V_F, r.value.V_S, r.value.yaw_rate};
    for (int q = 0; q < 3; ++q) {
      double p = num(f[4 + q]);
      check(std::fabs(got[q] - p) <= tol_of(p, table_max(map->raw(), q)), "twist value", line);
    }
  }
  return n;
}

long inverse_file(const std::string &dir) {
  std::ifstream in(dir + "/inverse.txt");
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    auto f = fields(line);
    auto map = f.size() == 10 ? find(f[0]) : std::nullopt;
    if (!map) {
      check(false, "inverse: malformed line", line);
      continue;
    }
    ++n;
    const ss_real vf = static_cast<ss_real>(num(f[1])), r = static_cast<ss_real>(num(f[2]));
    Status want = parse_status(f[6]);
    skidsteer::Result<skidsteer::WheelSpeeds> got{Status::bad_argument, {0, 0}};
    if (std::atoi(f[3].c_str()) != 0) {
      skidsteer::InverseInfo info{0, 0, 0, false};
      got = map->inverse_from(vf, r,
                              {static_cast<ss_real>(num(f[4])), static_cast<ss_real>(num(f[5]))},
                              &info);
      int its = std::atoi(f[9].c_str());
      if (its >= 0 && want != Status::not_finite) check(info.iterations == its, "iterations", line);
    } else {
      got = map->inverse(vf, r);
      check(map->inverse_opt(vf, r).has_value() == (want == Status::ok), "inverse_opt", line);
    }
    check(got.status == want, "inverse status", line);
    if (!got.ok() || want != Status::ok) continue;
    double scale = std::fmax(std::fmax(1.0, std::fabs(map->raw().v1.lo)),
                             std::fmax(std::fabs(map->raw().v1.hi),
                                       std::fmax(std::fabs(map->raw().v2.lo),
                                                 std::fabs(map->raw().v2.hi))));
#ifdef SS_REAL_FLOAT
    double tl = kRel * scale, tr = tl;
#else
    (void)scale;
    double tl = kRel * std::fmax(1.0, std::fabs(num(f[7])));
    double tr = kRel * std::fmax(1.0, std::fabs(num(f[8])));
#endif
    check(std::fabs(got.value.left - num(f[7])) <= tl, "inverse left", line);
    check(std::fabs(got.value.right - num(f[8])) <= tr, "inverse right", line);
  }
  return n;
}

long equivalent_file(const std::string &dir) {
  std::ifstream in(dir + "/equivalent.txt");
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    auto f = fields(line);
    if (f.size() != 9) {
      check(false, "equivalent: malformed line", line);
      continue;
    }
    ++n;
    skidsteer::EquivalentDrive d(static_cast<ss_real>(num(f[1])), static_cast<ss_real>(num(f[2])));
    const ss_real a = static_cast<ss_real>(num(f[3])), b = static_cast<ss_real>(num(f[4]));
    Status want = parse_status(f[5]);
    double got[3] = {0, 0, 0};
    Status st;
    if (f[0] == "inverse") {
      auto r = d.inverse(a, b);
      st = r.status;
      got[0] = r.value.left, got[1] = r.value.right;
    } else {
      auto r = d.twist(a, b);
      st = r.status;
      got[0] = r.value.V_F, got[1] = r.value.V_S, got[2] = r.value.yaw_rate;
    }
    check(st == want, "equivalent status", line);
    if (st != Status::ok || want != Status::ok) continue;
    for (int q = 0; q < 3; ++q) {
      double p = num(f[6 + q]);
      check(std::fabs(got[q] - p) <= kRel * std::fmax(1.0, std::fabs(p)), "equivalent value", line);
    }
  }
  return n;
}

long odometry_file(const std::string &dir) {
  std::ifstream in(dir + "/odometry.txt");
  std::string line;
  long n = 0, left = 0;
  std::optional<skidsteer::Odometry> odo;
  ss_real dt = 0;
  while (std::getline(in, line)) {
    auto f = fields(line);
    if (f.size() == 8 && f[0] == "RUN") {
      auto map = find(f[2]);
      if (!map) {
        check(false, "odometry: unknown map", line);
        continue;
      }
      odo.emplace(*map, skidsteer::Pose{static_cast<ss_real>(num(f[5])),
                                        static_cast<ss_real>(num(f[6])),
                                        static_cast<ss_real>(num(f[7])), 0});
      left = std::atol(f[3].c_str());
      dt = static_cast<ss_real>(num(f[4]));
      continue;
    }
    if (f.size() != 7 || !odo || left <= 0) {
      check(false, "odometry: malformed line", line);
      continue;
    }
    ++n;
    --left;
    Status s = odo->update(static_cast<ss_real>(num(f[0])), static_cast<ss_real>(num(f[1])), dt);
    check(s == Status::ok, "odometry update", line);
    const auto &p = odo->pose();
    double txy = num(f[5]), tyaw = num(f[6]);
    check(std::fabs(p.x - num(f[2])) <= txy && std::fabs(p.y - num(f[3])) <= txy &&
              std::fabs(std::remainder(p.yaw - num(f[4]), 6.283185307179586)) <= tyaw,
          "odometry pose", line);
  }
  check(left == 0, "odometry runs complete", "(end)");
  return n;
}

void contract() {
  skidsteer::Map m(utar_map);
  check(m.check() == Status::ok, "Map::check", "utar");
  auto bad = m.twist(std::nan(""), 0);
  check(!bad && bad.status == Status::not_finite && !bad.optional(), "Result on failure", "nan");
  check(std::strcmp(skidsteer::to_string(Status::outside), ss_status_string(SS_OUTSIDE)) == 0,
        "to_string", "outside");
  // an odometry update that fails keeps the pose
  skidsteer::Odometry odo(m, skidsteer::Pose{1, 2, 3, 0});
  check(odo.update(5, 0, static_cast<ss_real>(0.1)) == Status::outside && odo.pose().x == 1 &&
            odo.pose().y == 2 && odo.pose().yaw == 3,
        "Odometry keeps its pose on failure", "(5, 0)");
  check(odo.failed_updates() == 1 && odo.last_status() == Status::outside,
        "Odometry reports the failure", "(5, 0)");
  check(odo.update(0, 0, std::nanf("")) == Status::not_finite && odo.failed_updates() == 2,
        "Odometry: NaN dt", "(0, 0, NaN)");
  check(odo.update(static_cast<ss_real>(0.1), static_cast<ss_real>(0.1),
                   static_cast<ss_real>(0.1)) == Status::ok &&
            odo.last_status() == Status::ok && odo.failed_updates() == 2,
        "control: an update in the grid", "(0.1, 0.1)");
  // the yaw wraps in the wrapper too: 3 rad + 0.5 rad -> 3.5 - 2 pi
  auto w = skidsteer::step(skidsteer::Pose{0, 0, 3, 0}, skidsteer::Twist{0, 0, 1},
                           static_cast<ss_real>(0.5));
  check(w.ok() && std::fabs(w.value.yaw - (3.5 - 6.283185307179586)) < 1e-6, "step wraps yaw",
        "(3 + 0.5 rad)");
  auto pr = skidsteer::step(skidsteer::Pose{0, 0, 0, 0}, skidsteer::Twist{1, 0, 0}, 2);
  check(pr.ok() && pr.value.x == 2 && pr.value.y == 0 && pr.value.yaw == 0,
        "step straight line", "(1 m/s for 2 s)");
  auto nanstep = skidsteer::step(skidsteer::Pose{1, 0, 0, 0},
                                 skidsteer::Twist{std::nanf(""), 0, 0}, 1);
  check(!nanstep && nanstep.value.x == 1, "step refuses NaN and keeps the pose", "NaN");
  {
    // skidsteer::Odometry over one hour in 10 ms steps at constant side speeds (a spin
    // near 1 rad/s on the U.T.A.R. map): the heading stays within 1e-4 rad of the closed
    // form of the same inputs, N (yaw_rate dt) in double, wrapped (issue 22)
    skidsteer::Odometry hour(m);
    const ss_real dt = static_cast<ss_real>(0.01);
    const ss_real vl = static_cast<ss_real>(-0.4), vr = static_cast<ss_real>(0.4);
    auto tw = m.twist(vl, vr);
    bool all_ok = tw.ok();
    const double theta = static_cast<double>(tw.value.yaw_rate * dt);  // the runtime's product
    double worst = 0;
    for (long k = 1; k <= 360000 && all_ok; ++k) {
      all_ok = hour.update(vl, vr, dt) == Status::ok;
      if (k % 1000 == 0)
        worst = std::fmax(worst, std::fabs(std::remainder(
                                     static_cast<double>(hour.pose().yaw) - k * theta,
                                     6.283185307179586)));
    }
    check(all_ok && worst < 1e-4, "Odometry heading over an hour", std::to_string(worst));
    std::printf("skidsteer::Odometry, 1 h in 10 ms steps at %.3f rad/s: heading error at most "
                "%.3g rad\n", theta / 0.01, worst);
  }
  // a budget on the inverse, in the wrapper
  skidsteer::InverseInfo info{0, 0, 0, false};
  auto budget = m.inverse_budget(static_cast<ss_real>(0.7), static_cast<ss_real>(0.3), 3, &info);
  check(budget.status == Status::no_convergence && info.budget_hit && info.evaluations <= 3,
        "inverse_budget stops at its budget", "(0.7, 0.3), 3");
  auto free_ = m.inverse_budget(static_cast<ss_real>(0.2), static_cast<ss_real>(0.1), 0, &info);
  check(free_.ok() && !info.budget_hit, "control: no budget", "(0.2, 0.1)");
  // the adaptation wrapper: a bad configuration refuses every update
  auto cfg = skidsteer::Adapter::default_config();
  skidsteer::Adapter unset(cfg);
  check(unset.status() == Status::bad_argument &&
            unset.update(0, 1, 1, static_cast<ss_real>(0.01)) == Status::bad_argument,
        "Adapter: b_prior unset", "(defaults)");
  cfg.b_prior = static_cast<ss_real>(0.8), cfg.b_prior_sigma = static_cast<ss_real>(0.1);
  skidsteer::Adapter ad(cfg);
  check(ad.status() == Status::ok && ad.holds(), "Adapter: configured", "(b 0.8)");
  for (int k = 0; k < 3000; ++k) {  // a robot whose b_eq is 1.0 m: yaw rate = dv / 1.0
    const ss_real vl = static_cast<ss_real>(-0.2 + 0.1 * std::sin(0.01 * k));
    const ss_real vr = static_cast<ss_real>(0.3);
    check(ad.update(vl, vr, vr - vl, static_cast<ss_real>(0.01),
                    static_cast<ss_real>(0.5) * (vl + vr)) == Status::ok,
          "Adapter: update", "(sim)");
  }
  auto b = ad.b_eq();
  check(b.ok() && std::fabs(b.value - 1) < 0.02, "Adapter: b_eq converges to 1 m", "(sim)");
  check(ad.update(0, 1, 1, -1) == Status::bad_argument, "Adapter: dt < 0", "(dt -1)");
  // the turning-resistance monitor: a reference of 4 A straight and 60 A/(m/s) turning;
  // a steady turn that draws only the straight current (ice) flags it within 5 s
  cfg.current_base = 4, cfg.current_per_dv = 60;
  skidsteer::Adapter ice(cfg);
  int flagged_at = -1;
  for (int k = 0; k < 1000 && flagged_at < 0; ++k) {
    check(ice.update(static_cast<ss_real>(0.1), static_cast<ss_real>(0.4),
                     static_cast<ss_real>(0.375), static_cast<ss_real>(0.01),
                     std::numeric_limits<ss_real>::quiet_NaN(), 2, -2) == Status::ok,
          "Adapter: update with currents", "(ice)");
    if (!ice.holds()) flagged_at = k;
  }
  // steady after 0.5 s, then 2 s / (0.5 - 0) = 4 s of CUSUM: flagged at 4.5 s
  check(flagged_at >= 440 && flagged_at <= 460 && ice.flags() == SS_ADAPT_FLAG_TURNING,
        "Adapter: the turning resistance flags ice", "(ice)");
  constexpr skidsteer::EquivalentDrive d(static_cast<ss_real>(0.8), 1);
  static_assert(d.forward_gain() == 1, "constexpr wrapper");
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s VECTOR_DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  long counts[4] = {twist_file(dir), inverse_file(dir), equivalent_file(dir), odometry_file(dir)};
  contract();
  for (long c : counts)
    if (c == 0) check(false, "a vector file is missing or empty", dir);
  std::printf("C++ wrapper (%s): %ld twist, %ld inverse, %ld equivalent, %ld odometry vectors\n",
#ifdef SS_REAL_FLOAT
              "float",
#else
              "double",
#endif
              counts[0], counts[1], counts[2], counts[3]);
  std::printf("%ld passed, %ld failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
