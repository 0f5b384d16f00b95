// skidsteer.hpp - thin C++17 wrapper of the skidsteer C runtime (skidsteer.h), for
// ros2_control controllers and micro-ROS nodes. Header-only over the runtime (compile
// skidsteer.c as C, or define SKIDSTEER_IMPLEMENTATION in one C++ file before including
// skidsteer.h, and link it). No allocation, no exceptions, no RTTI needed: every call is
// the C function of the same name, with its status carried in a Result or std::optional.
// Status and Result are [[nodiscard]]: a status cannot be dropped without a warning.
// Units, frames, precision and worst-case operation counts: see skidsteer.h.
// BSD-3-Clause.
#ifndef SKIDSTEER_HPP
#define SKIDSTEER_HPP

#include <limits>
#include <optional>

#include "skidsteer.h"

namespace skidsteer {

using real = ss_real;  // double, or float with -DSS_REAL_FLOAT

enum class [[nodiscard]] Status : int {
  ok = SS_OK,
  outside = SS_OUTSIDE,
  not_finite = SS_NOT_FINITE,
  infeasible = SS_INFEASIBLE,
  no_convergence = SS_NO_CONVERGENCE,
  unconverged_cell = SS_UNCONVERGED_CELL,
  bad_argument = SS_BAD_ARGUMENT,
};

[[nodiscard]] inline const char *to_string(Status s) noexcept {
  return ss_status_string(static_cast<ss_status>(s));
}

using Twist = ss_twist;  // V_F, V_S (m/s), yaw_rate (rad/s), body frame
using Pose = ss_pose;    // x, y (m), yaw (rad, wrapped into (-pi, pi]), yaw_lo (rad, float
                         // builds' carried rounding; 0 when you set a pose: Pose{x, y, yaw, 0})

struct WheelSpeeds {
  real left;   // m/s, circumferential speed of the left side (v1)
  real right;  // m/s, right side (v2)
};

// A value and the status it came with; the value is meaningful only when ok().
template <class T>
struct [[nodiscard]] Result {
  Status status;
  T value;
  constexpr bool ok() const noexcept { return status == Status::ok; }
  constexpr explicit operator bool() const noexcept { return ok(); }
  // The value as std::optional (empty unless ok()).
  constexpr std::optional<T> optional() const noexcept {
    return ok() ? std::optional<T>(value) : std::nullopt;
  }
};

struct InverseInfo {
  int iterations;   // Newton steps
  int evaluations;  // cell evaluations
  real residual;    // m/s
  bool budget_hit;  // the call's evaluation budget stopped it
};

// A view of a map (e.g. `robot_map` from `skidsteer export c --name robot`); the map's
// tables must outlive the view. Copyable, two pointers' worth of state.
class Map {
 public:
  constexpr explicit Map(const ss_map &m) noexcept : m_(&m) {}

  // Steady twist at side speeds (m/s): ss_map_twist.
  Result<Twist> twist(real v_left, real v_right) const noexcept {
    Twist t{0, 0, 0};
    Status s = static_cast<Status>(ss_map_twist(m_, v_left, v_right, &t));
    return {s, t};
  }
  std::optional<Twist> twist_opt(real v_left, real v_right) const noexcept {
    return twist(v_left, v_right).optional();
  }

  // Side speeds for a wanted V_F (m/s) and yaw rate (rad/s): ss_map_inverse.
  Result<WheelSpeeds> inverse(real V_F, real yaw_rate) const noexcept {
    WheelSpeeds w{0, 0};
    Status s = static_cast<Status>(ss_map_inverse(m_, V_F, yaw_rate, &w.left, &w.right));
    return {s, w};
  }
  std::optional<WheelSpeeds> inverse_opt(real V_F, real yaw_rate) const noexcept {
    return inverse(V_F, yaw_rate).optional();
  }
  // The same from a start of your own (e.g. the last control step's answer), with the
  // iteration report: ss_map_inverse_ex.
  // max_evaluations > 0 bounds the call's cost (ss_map_inverse_opt; skidsteer.h states
  // the flops per evaluation): a real-time budget; 0 is no budget beyond the limits.
  Result<WheelSpeeds> inverse_from(real V_F, real yaw_rate, WheelSpeeds guess,
                                   InverseInfo *info = nullptr,
                                   int max_evaluations = 0) const noexcept {
    const real g[2] = {guess.left, guess.right};
    return inverse_opt(V_F, yaw_rate, g, max_evaluations, info);
  }
  // The default start with a budget of cell evaluations.
  Result<WheelSpeeds> inverse_budget(real V_F, real yaw_rate, int max_evaluations,
                                     InverseInfo *info = nullptr) const noexcept {
    return inverse_opt(V_F, yaw_rate, nullptr, max_evaluations, info);
  }

  Status check() const noexcept { return static_cast<Status>(ss_map_check(m_)); }
  const ss_map &raw() const noexcept { return *m_; }

 private:
  Result<WheelSpeeds> inverse_opt(real V_F, real yaw_rate, const real *guess,
                                  int max_evaluations, InverseInfo *info) const noexcept {
    WheelSpeeds w{0, 0};
    ss_inverse_options opt{guess, max_evaluations};
    ss_inverse_info in{0, 0, 0, 0};
    Status s = static_cast<Status>(
        ss_map_inverse_opt(m_, V_F, yaw_rate, &opt, &w.left, &w.right, &in));
    if (info != nullptr)
      *info = InverseInfo{in.iterations, in.evaluations, in.residual, in.budget_hit != 0};
    return {s, w};
  }
  const ss_map *m_;
};

// The equivalent differential drive with constant chi: ss_equivalent_twist / _inverse.
class EquivalentDrive {
 public:
  constexpr EquivalentDrive(real b_eq, real forward_gain = 1) noexcept
      : b_eq_(b_eq), gain_(forward_gain) {}
  Result<Twist> twist(real v_left, real v_right) const noexcept {
    Twist t{0, 0, 0};
    Status s =
        static_cast<Status>(ss_equivalent_twist(b_eq_, gain_, v_left, v_right, &t));
    return {s, t};
  }
  Result<WheelSpeeds> inverse(real V_F, real yaw_rate) const noexcept {
    WheelSpeeds w{0, 0};
    Status s = static_cast<Status>(
        ss_equivalent_inverse(b_eq_, gain_, V_F, yaw_rate, &w.left, &w.right));
    return {s, w};
  }
  constexpr real b_eq() const noexcept { return b_eq_; }
  constexpr real forward_gain() const noexcept { return gain_; }

 private:
  real b_eq_, gain_;
};

// Exact-arc pose integration, yaw wrapped: ss_pose_step. The value is the new pose when
// ok(), the old one otherwise (NaN or inf in, a yaw beyond 1e9 rad).
inline Result<Pose> step(Pose pose, const Twist &twist, real dt) noexcept {
  Pose p = pose;
  Status s = static_cast<Status>(ss_pose_step(&p, &twist, dt));
  return {s, s == Status::ok ? p : pose};
}

// Odometry from side speeds through a map: each update looks up the steady twist and
// integrates it exactly over dt (yaw wrapped into (-pi, pi], in float with its rounding
// carried). A failed update (outside the grid, NaN, a hole in the map, a bad dt) does not
// move the pose: its status is returned ([[nodiscard]]: handle it, e.g. by stepping the
// equivalent drive's twist with step() and reset()), counted in failed_updates() and kept
// in last_status(), so that a pose frozen outside the grid never goes unnoticed.
class Odometry {
 public:
  constexpr explicit Odometry(const Map &map, Pose start = Pose{0, 0, 0, 0}) noexcept
      : map_(map), pose_(start) {}
  Status update(real v_left, real v_right, real dt) noexcept {
    Result<Twist> t = map_.twist(v_left, v_right);
    Status s = t.status;
    if (t.ok()) {
      s = static_cast<Status>(ss_pose_step(&pose_, &t.value, dt));
      if (s == Status::ok) twist_ = t.value;
    }
    last_ = s;
    if (s != Status::ok) ++failed_;
    return s;
  }
  constexpr const Pose &pose() const noexcept { return pose_; }
  constexpr const Twist &twist() const noexcept { return twist_; }
  constexpr Status last_status() const noexcept { return last_; }
  constexpr long failed_updates() const noexcept { return failed_; }
  void reset(Pose p = Pose{0, 0, 0, 0}) noexcept { pose_ = p; }

 private:
  Map map_;
  Pose pose_;
  Twist twist_{0, 0, 0};
  Status last_ = Status::ok;
  long failed_ = 0;
};

// Online adaptation of the equivalent drive (ss_adapt_*): b_eq and the forward gain from
// encoders and a gyro, and whether the calibration still holds. The configuration is
// validated on construction (status(); every update returns bad_argument when it was
// refused). Fixed cost per update, no allocation.
class Adapter {
 public:
  using Config = ss_adapt_config;
  using State = ss_adapt_state;
  // The defaults of skidsteer.h; set b_prior and b_prior_sigma (m) before use.
  static Config default_config() noexcept { return ss_adapt_config_default(); }
  explicit Adapter(const Config &cfg) noexcept : cfg_(cfg), state_{} {
    status_ = static_cast<Status>(ss_adapt_init(&state_, &cfg_));
  }
  Status status() const noexcept { return status_; }
  // Side speeds (m/s), measured yaw rate (rad/s), dt (s, > 0), forward speed (m/s; NaN:
  // none): ss_adapt_update. The state is unchanged unless ok.
  Status update(real v_left, real v_right, real yaw_rate, real dt,
                real v_x = std::numeric_limits<real>::quiet_NaN()) noexcept {
    if (status_ != Status::ok) return status_;
    return static_cast<Status>(
        ss_adapt_update(&state_, &cfg_, v_left, v_right, yaw_rate, dt, v_x));
  }
  // The same with the motor currents i_left, i_right (A per side; NaN: none) for the
  // turning-resistance monitor: ss_adapt_update_currents.
  Status update(real v_left, real v_right, real yaw_rate, real dt, real v_x, real i_left,
                real i_right) noexcept {
    if (status_ != Status::ok) return status_;
    return static_cast<Status>(ss_adapt_update_currents(&state_, &cfg_, v_left, v_right,
                                                        yaw_rate, dt, v_x, i_left, i_right));
  }
  Result<real> b_eq() const noexcept {  // m
    real b = 0;
    Status s = static_cast<Status>(ss_adapt_b_eq(&state_, &b, nullptr));
    return {s, b};
  }
  Result<real> sigma_b() const noexcept {  // m
    real sb = 0;
    Status s = static_cast<Status>(ss_adapt_b_eq(&state_, nullptr, &sb));
    return {s, sb};
  }
  Result<real> gain() const noexcept {
    real g = 0;
    Status s = static_cast<Status>(ss_adapt_gain(&state_, &g, nullptr));
    return {s, g};
  }
  Result<real> sigma_gain() const noexcept {
    real sg = 0;
    Status s = static_cast<Status>(ss_adapt_gain(&state_, nullptr, &sg));
    return {s, sg};
  }
  bool holds() const noexcept { return state_.holds != 0; }  // false: recalibrate
  // SS_ADAPT_FLAG_YAW | _FORWARD | _TURNING: the monitors over their thresholds
  int flags() const noexcept { return state_.flags; }
  const State &state() const noexcept { return state_; }
  const Config &config() const noexcept { return cfg_; }

 private:
  Config cfg_;
  State state_;
  Status status_;
};

}  // namespace skidsteer

#endif  // SKIDSTEER_HPP
