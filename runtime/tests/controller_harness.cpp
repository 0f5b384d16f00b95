// controller_harness.cpp - drives runtime/examples/controller_sketch.cpp through its
// lifecycle against the stand-in headers (runtime/tests/ros2_control_standin, NOT ROS) and
// an ideal hardware (wheel states = commands): on_init, parameters, on_configure, the
// interfaces loaned in an order of their own (found by name), on_activate, 5 s of a
// 0.3 m/s, 0.4 rad/s arc with odometry published, a command beyond the map, NaN feedback,
// a bad parameter and a missing interface. Prints "ok" and exits 0 when all hold.
#include <cmath>
#include <cstdio>

#define ROBOT_MAP_IMPLEMENTATION  // this program's one copy of the map
#include "controller_sketch.cpp"

namespace {
int failed = 0;
void expect(bool ok, const char *what) {
  if (!ok) {
    ++failed;
    std::printf("FAIL %s\n", what);
  }
}
using hardware_interface::Handle;

struct Rig {  // four wheels; the controller manager loans right before left, state-first
  std::vector<Handle> cmd{{"fr_wheel/velocity"}, {"rr_wheel/velocity"}, {"fl_wheel/velocity"},
                          {"rl_wheel/velocity"}};
  std::vector<Handle> state = cmd;
  SkidSteerController c;
  controller_interface::CallbackReturn start(double radius, bool drop_one = false) {
    c.on_init();
    auto n = c.get_node();
    n->set_parameter("left_wheel_names", rclcpp::Parameter(std::vector<std::string>{"fl_wheel", "rl_wheel"}));
    n->set_parameter("right_wheel_names", rclcpp::Parameter(std::vector<std::string>{"fr_wheel", "rr_wheel"}));
    n->set_parameter("wheel_radius", rclcpp::Parameter(radius));
    if (c.on_configure(rclcpp_lifecycle::State{}) != controller_interface::CallbackReturn::SUCCESS)
      return controller_interface::CallbackReturn::ERROR;
    std::vector<hardware_interface::LoanedCommandInterface> ci;
    std::vector<hardware_interface::LoanedStateInterface> si;
    for (auto &h : cmd) ci.emplace_back(h);
    for (size_t k = 0; k < state.size() - (drop_one ? 1 : 0); ++k) si.emplace_back(state[k]);
    c.assign_interfaces(std::move(ci), std::move(si));
    return c.on_activate(rclcpp_lifecycle::State{});
  }
  void command(double vx, double wz) {
    auto m = std::make_shared<geometry_msgs::msg::TwistStamped>();
    m->twist.linear.x = vx, m->twist.angular.z = wz;
    c.cmd_subscription()->callback(m);
  }
  controller_interface::return_type step(int k) {
    auto r = c.update(rclcpp::Time(0.01 * k), rclcpp::Duration::from_seconds(0.01));
    for (size_t j = 0; j < cmd.size(); ++j) state[j].value = cmd[j].value;  // ideal motors
    return r;
  }
};
}  // namespace

int main() {
  using controller_interface::CallbackReturn;
  using controller_interface::return_type;
  Rig rig;
  expect(rig.start(0.1) == CallbackReturn::SUCCESS, "configure and activate");
  rig.command(0.3, 0.4);
  bool all_ok = true;
  for (int k = 0; k < 500; ++k) all_ok = rig.step(k) == return_type::OK && all_ok;
  expect(all_ok, "500 updates return OK");
  const auto &p = rig.c.odometry().pose();
  // the first step starts from rest, so 499 steps carry the commanded yaw rate
  expect(std::fabs(static_cast<double>(p.yaw) - 0.4 * 4.99) < 1e-5, "odometry yaw 1.996 rad");
  const auto &pub = rig.c.odom_publisher()->published;
  expect(pub.size() == 500, "one odometry message per update");
  expect(!pub.empty() && std::fabs(2 * std::atan2(pub.back().pose.pose.orientation.z,
                                                  pub.back().pose.pose.orientation.w) -
                                   static_cast<double>(p.yaw)) < 1e-12,
         "published orientation is the pose's yaw");
  std::printf("after 5 s of (0.3 m/s, 0.4 rad/s): x %.6f m, y %.6f m, yaw %.6f rad; %zu "
              "odometry messages\n", static_cast<double>(p.x), static_cast<double>(p.y),
              static_cast<double>(p.yaw), pub.size());
  // beyond the map (0.8 m/s on a +-0.5 m/s grid): the fallback, scaled into the grid
  rig.command(0.8, 0.0);
  expect(rig.step(500) == return_type::OK, "over-range command: update OK");
  expect(rig.c.command_fallbacks() == 1 &&
             std::fabs(rig.cmd[2].value * 0.1 - static_cast<double>(robot_map.v1.hi)) < 1e-9,
         "over-range command scaled to the grid's edge");
  std::printf("wheel command for 0.8 m/s: %.4f rad/s (command fallbacks %ld)\n", rig.cmd[2].value,
              rig.c.command_fallbacks());
  // NaN feedback is refused and the pose kept
  const skidsteer::Pose before = rig.c.odometry().pose();
  rig.state[1].value = std::nan("");
  expect(rig.c.update(rclcpp::Time(5.02), rclcpp::Duration::from_seconds(0.01)) ==
             return_type::ERROR && rig.c.refused_feedback() == 1 &&
             rig.c.odometry().pose().x == before.x,
         "NaN wheel state refused, pose kept");
  // a bad parameter, and a missing interface (controls: the rig above)
  Rig bad_radius;
  expect(bad_radius.start(0.0) == CallbackReturn::ERROR, "wheel_radius 0 refused");
  Rig missing;
  expect(missing.start(0.1, true) == CallbackReturn::ERROR, "a missing state interface refused");
  expect(rig.c.on_deactivate(rclcpp_lifecycle::State{}) == CallbackReturn::SUCCESS &&
             rig.cmd[0].value == 0 && rig.cmd[3].value == 0,
         "deactivate stops the wheels");
  std::printf("%s\n", failed == 0 ? "ok" : "FAILED");
  return failed == 0 ? 0 : 1;
}
