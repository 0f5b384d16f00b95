// controller_sketch.cpp - a ros2_control controller for a skid-steered robot built on the
// skidsteer runtime: odometry from the wheel states through the map (slip included),
// published as nav_msgs/Odometry, and cmd_vel to wheel speeds through the map's inverse
// (the slip feed-forward diff_drive_controller lacks), under a fixed evaluation budget.
//
// WHAT IS TESTED HERE, AND WHAT IS NOT. The sketch is written against the ros2_control
// API as its documentation states it (rolling): ControllerInterface's on_init,
// command/state_interface_configuration, on_configure, on_activate, on_deactivate and
// update(time, period); interfaces looked up by name (not by position);
// LoanedStateInterface::get_optional<double>() and LoanedCommandInterface::set_value(),
// whose [[nodiscard]] bool is checked; realtime_tools::RealtimePublisher::try_publish and
// RealtimeBuffer. This project compiles and runs it ONLY against the runtime and minimal
// stand-in headers (runtime/tests/ros2_control_standin: the same include paths, names and
// signatures, no ROS), driven by runtime/tests/controller_harness.cpp. It has not been
// compiled against ROS 2 here: in a ROS 2 package add the pluginlib export
// (PLUGINLIB_EXPORT_CLASS(SkidSteerController, controller_interface::ControllerInterface)),
// a plugin description and the package's CMake, and expect to adapt details to your
// distribution (e.g. Humble's get_value() instead of get_optional()).
//
//   skidsteer export c --robot utar -o gen
//   cc -std=c99 -O2 -c gen/skidsteer.c -o skidsteer.o
//   c++ -std=c++17 -Igen -Iruntime/examples -Iruntime/tests/ros2_control_standin
//       runtime/tests/controller_harness.cpp skidsteer.o -o controller_harness
//
// Parameters: left_wheel_names, right_wheel_names (joint names; each has a "velocity"
// command and state interface, rad/s), wheel_radius (m), inverse_budget (cell
// evaluations per control step, default 12: at most 102 x 12 + 28 = 1,252 flops, see
// skidsteer.h).
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "controller_interface/controller_interface.hpp"
#include "geometry_msgs/msg/twist_stamped.hpp"
#include "hardware_interface/types/hardware_interface_type_values.hpp"
#include "nav_msgs/msg/odometry.hpp"
#include "realtime_tools/realtime_buffer.hpp"
#include "realtime_tools/realtime_publisher.hpp"

#include "robot_map.h"  // from skidsteer export c (ROBOT_MAP_IMPLEMENTATION in one file)
#include "skidsteer.hpp"

class SkidSteerController : public controller_interface::ControllerInterface {
 public:
  using CallbackReturn = controller_interface::CallbackReturn;
  using real = skidsteer::real;

  SkidSteerController()
      : map_(robot_map), odometry_(map_), fallback_(ROBOT_B_EQ, ROBOT_FORWARD_GAIN) {}

  CallbackReturn on_init() override {
    auto_declare<std::vector<std::string>>("left_wheel_names", {});
    auto_declare<std::vector<std::string>>("right_wheel_names", {});
    auto_declare<double>("wheel_radius", 0.0);
    auto_declare<double>("inverse_budget", 12.0);
    return CallbackReturn::SUCCESS;
  }

  // Parameters are read and checked here, not in update(); the map is checked once.
  CallbackReturn on_configure(const rclcpp_lifecycle::State &) override {
    auto node = get_node();
    left_names_ = node->get_parameter("left_wheel_names").as_string_array();
    right_names_ = node->get_parameter("right_wheel_names").as_string_array();
    radius_ = node->get_parameter("wheel_radius").as_double();
    const double budget = node->get_parameter("inverse_budget").as_double();
    if (left_names_.empty() || right_names_.empty() || !(radius_ > 0) ||
        !std::isfinite(radius_) || !(budget >= 3 && budget <= SS_INVERSE_MAX_EVALUATIONS))
      return CallbackReturn::ERROR;
    budget_ = static_cast<int>(budget);
    if (map_.check() != skidsteer::Status::ok) return CallbackReturn::ERROR;
    cmd_sub_ = node->create_subscription<geometry_msgs::msg::TwistStamped>(
        "~/cmd_vel", rclcpp::SystemDefaultsQoS(),
        [this](std::shared_ptr<geometry_msgs::msg::TwistStamped> msg) {
          cmd_.writeFromNonRT(*msg);  // not real-time: the executor's thread
        });
    odom_pub_ = node->create_publisher<nav_msgs::msg::Odometry>("~/odom",
                                                                 rclcpp::SystemDefaultsQoS());
    rt_odom_ = std::make_unique<realtime_tools::RealtimePublisher<nav_msgs::msg::Odometry>>(
        odom_pub_);
    return CallbackReturn::SUCCESS;
  }

  controller_interface::InterfaceConfiguration command_interface_configuration() const override {
    return {controller_interface::interface_configuration_type::INDIVIDUAL, names()};
  }
  controller_interface::InterfaceConfiguration state_interface_configuration() const override {
    return {controller_interface::interface_configuration_type::INDIVIDUAL, names()};
  }

  // The loaned interfaces come in no promised order: find each wheel's by its name.
  CallbackReturn on_activate(const rclcpp_lifecycle::State &) override {
    left_cmd_.clear(), right_cmd_.clear(), left_state_.clear(), right_state_.clear();
    for (const auto &n : left_names_) {
      if (!find(command_interfaces_, n, left_cmd_) || !find(state_interfaces_, n, left_state_))
        return CallbackReturn::ERROR;
    }
    for (const auto &n : right_names_) {
      if (!find(command_interfaces_, n, right_cmd_) || !find(state_interfaces_, n, right_state_))
        return CallbackReturn::ERROR;
    }
    odometry_.reset();
    last_ok_ = false;
    return CallbackReturn::SUCCESS;
  }

  CallbackReturn on_deactivate(const rclcpp_lifecycle::State &) override {
    bool ok = true;  // stop the wheels
    for (auto *c : left_cmd_) ok = c->set_value(0.0) && ok;
    for (auto *c : right_cmd_) ok = c->set_value(0.0) && ok;
    return ok ? CallbackReturn::SUCCESS : CallbackReturn::ERROR;
  }

  controller_interface::return_type update(const rclcpp::Time &time,
                                           const rclcpp::Duration &period) override {
    const real dt = static_cast<real>(period.seconds());
    // 1. feedback: mean wheel angular speed per side (rad/s) -> side speed (m/s). A missing
    // or non-finite state is refused (as diff_drive_controller does): no odometry step
    double v_left = 0, v_right = 0;
    if (!side_speed(left_state_, v_left) || !side_speed(right_state_, v_right)) {
      ++refused_feedback_;
      return controller_interface::return_type::ERROR;
    }
    // 2. odometry through the map; outside the grid (a wheel spinning freely) the
    // equivalent drive keeps counting, and the fallback is counted
    const skidsteer::Status s =
        odometry_.update(static_cast<real>(v_left), static_cast<real>(v_right), dt);
    skidsteer::Twist twist = odometry_.twist();
    if (s != skidsteer::Status::ok) {
      auto t = fallback_.twist(static_cast<real>(v_left), static_cast<real>(v_right));
      auto p = t.ok() ? skidsteer::step(odometry_.pose(), t.value, dt)
                      : skidsteer::Result<skidsteer::Pose>{t.status, odometry_.pose()};
      if (!p.ok()) return controller_interface::return_type::ERROR;
      odometry_.reset(p.value);
      twist = t.value;
      ++odometry_fallbacks_;
    }
    publish_odometry(time, twist);
    // 3. command: (V_F, yaw rate) -> side speeds; warm-started from the last good answer,
    // the default start after a failure (an over-range command warm-started from the grid's
    // edge is the inverse's worst case), and never more than budget_ cell evaluations
    const geometry_msgs::msg::TwistStamped cmd = *cmd_.readFromRT();
    const real vf = static_cast<real>(cmd.twist.linear.x);
    const real wz = static_cast<real>(cmd.twist.angular.z);
    auto w = last_ok_ ? map_.inverse_from(vf, wz, last_, nullptr, budget_)
                      : map_.inverse_budget(vf, wz, budget_);
    last_ok_ = w.ok();
    if (w.ok()) {
      last_ = w.value;
    } else {
      // not reachable within the map (or budget spent): the equivalent drive's speeds,
      // scaled so that both sides lie within the grid's bounds [lo, hi] (asymmetric grids
      // included); the robot then follows the path more slowly
      auto e = fallback_.inverse(vf, wz);
      if (!e.ok()) return controller_interface::return_type::ERROR;  // NaN command
      const double k = std::fmin(scale_into(e.value.left, robot_map.v1),
                                 scale_into(e.value.right, robot_map.v2));
      w.value = {static_cast<real>(k * e.value.left), static_cast<real>(k * e.value.right)};
      ++command_fallbacks_;
    }
    bool ok = true;
    for (auto *c : left_cmd_) ok = c->set_value(w.value.left / radius_) && ok;    // rad/s
    for (auto *c : right_cmd_) ok = c->set_value(w.value.right / radius_) && ok;
    return ok ? controller_interface::return_type::OK : controller_interface::return_type::ERROR;
  }

  const skidsteer::Odometry &odometry() const { return odometry_; }
  long odometry_fallbacks() const { return odometry_fallbacks_; }
  long command_fallbacks() const { return command_fallbacks_; }
  long refused_feedback() const { return refused_feedback_; }
  rclcpp::Subscription<geometry_msgs::msg::TwistStamped>::SharedPtr cmd_subscription() const {
    return cmd_sub_;
  }
  rclcpp::Publisher<nav_msgs::msg::Odometry>::SharedPtr odom_publisher() const { return odom_pub_; }

 private:
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto &n : left_names_) out.push_back(n + "/" + hardware_interface::HW_IF_VELOCITY);
    for (const auto &n : right_names_) out.push_back(n + "/" + hardware_interface::HW_IF_VELOCITY);
    return out;
  }
  template <class Loaned>
  static bool find(std::vector<Loaned> &all, const std::string &joint, std::vector<Loaned *> &out) {
    const std::string want = joint + "/" + hardware_interface::HW_IF_VELOCITY;
    for (auto &i : all)
      if (i.get_name() == want) {
        out.push_back(&i);
        return true;
      }
    return false;
  }
  bool side_speed(const std::vector<hardware_interface::LoanedStateInterface *> &side,
                  double &v) const {
    double sum = 0;
    for (const auto *s : side) {
      const std::optional<double> w = s->get_optional<double>();
      if (!w || !std::isfinite(*w)) return false;
      sum += *w;
    }
    v = radius_ * sum / static_cast<double>(side.size());
    return true;
  }
  static double scale_into(double v, const ss_axis &a) {  // largest k <= 1 with k v in [lo, hi]
    if (v > 0 && v > static_cast<double>(a.hi)) return static_cast<double>(a.hi) / v;
    if (v < 0 && v < static_cast<double>(a.lo)) return static_cast<double>(a.lo) / v;
    return 1.0;
  }
  void publish_odometry(const rclcpp::Time &time, const skidsteer::Twist &t) {
    nav_msgs::msg::Odometry msg;
    const skidsteer::Pose &p = odometry_.pose();
    msg.header.stamp = time;
    msg.header.frame_id = "odom";
    msg.child_frame_id = "base_link";  // the map's reference point: the COG
    msg.pose.pose.position.x = static_cast<double>(p.x);
    msg.pose.pose.position.y = static_cast<double>(p.y);
    msg.pose.pose.orientation.z = std::sin(0.5 * static_cast<double>(p.yaw));
    msg.pose.pose.orientation.w = std::cos(0.5 * static_cast<double>(p.yaw));
    msg.twist.twist.linear.x = static_cast<double>(t.V_F);
    msg.twist.twist.linear.y = static_cast<double>(t.V_S);  // skid: the lateral slip speed
    msg.twist.twist.angular.z = static_cast<double>(t.yaw_rate);
    if (!rt_odom_->try_publish(msg)) ++odometry_not_published_;  // busy: next cycle
  }

  skidsteer::Map map_;
  skidsteer::Odometry odometry_;
  skidsteer::EquivalentDrive fallback_;
  skidsteer::WheelSpeeds last_{0, 0};
  bool last_ok_ = false;
  std::vector<std::string> left_names_, right_names_;
  double radius_ = 0;
  int budget_ = 12;
  std::vector<hardware_interface::LoanedCommandInterface *> left_cmd_, right_cmd_;
  std::vector<hardware_interface::LoanedStateInterface *> left_state_, right_state_;
  realtime_tools::RealtimeBuffer<geometry_msgs::msg::TwistStamped> cmd_;
  rclcpp::Subscription<geometry_msgs::msg::TwistStamped>::SharedPtr cmd_sub_;
  rclcpp::Publisher<nav_msgs::msg::Odometry>::SharedPtr odom_pub_;
  std::unique_ptr<realtime_tools::RealtimePublisher<nav_msgs::msg::Odometry>> rt_odom_;
  long odometry_fallbacks_ = 0, command_fallbacks_ = 0, refused_feedback_ = 0,
       odometry_not_published_ = 0;
};
