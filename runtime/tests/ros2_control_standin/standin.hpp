// standin.hpp - MINIMAL STAND-INS for the few ROS 2 / ros2_control types that
// controller_sketch.cpp uses, so that runtime/test.sh can compile and run the sketch on a
// machine without ROS. NOT ROS: only the names and signatures the sketch touches, as the
// ros2_control (rolling) API documentation gives them:
//   controller_interface::ControllerInterface: on_init(), command_interface_configuration(),
//     state_interface_configuration(), on_configure/on_activate/on_deactivate(const State &),
//     update(const rclcpp::Time &, const rclcpp::Duration &), get_node(), auto_declare<T>(),
//     the loaned command_interfaces_ / state_interfaces_;
//   hardware_interface::LoanedCommandInterface: get_name(), [[nodiscard]] bool set_value<T>(),
//     [[nodiscard]] std::optional<T> get_optional<T>(); LoanedStateInterface: get_name(),
//     get_optional<T>();
//   realtime_tools::RealtimePublisher<T>::try_publish(msg), RealtimeBuffer<T>
//     writeFromNonRT() / readFromRT();
//   nav_msgs::msg::Odometry, geometry_msgs::msg::TwistStamped (the fields used).
// In a ROS 2 package the sketch includes the real headers instead (same include paths).
#ifndef SKIDSTEER_ROS2_CONTROL_STANDIN_HPP
#define SKIDSTEER_ROS2_CONTROL_STANDIN_HPP

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace builtin_interfaces::msg {
struct Time {
  int sec = 0;
  unsigned nanosec = 0;
};
}  // namespace builtin_interfaces::msg

namespace std_msgs::msg {
struct Header {
  builtin_interfaces::msg::Time stamp;
  std::string frame_id;
};
}  // namespace std_msgs::msg

namespace geometry_msgs::msg {
struct Vector3 {
  double x = 0, y = 0, z = 0;
};
struct Point {
  double x = 0, y = 0, z = 0;
};
struct Quaternion {
  double x = 0, y = 0, z = 0, w = 1;
};
struct Pose {
  Point position;
  Quaternion orientation;
};
struct PoseWithCovariance {
  Pose pose;
  double covariance[36] = {};
};
struct Twist {
  Vector3 linear, angular;
};
struct TwistWithCovariance {
  Twist twist;
  double covariance[36] = {};
};
struct TwistStamped {
  std_msgs::msg::Header header;
  Twist twist;
};
}  // namespace geometry_msgs::msg

namespace nav_msgs::msg {
struct Odometry {
  std_msgs::msg::Header header;
  std::string child_frame_id;
  geometry_msgs::msg::PoseWithCovariance pose;
  geometry_msgs::msg::TwistWithCovariance twist;
};
}  // namespace nav_msgs::msg

namespace rclcpp {
class Time {
 public:
  explicit Time(double s = 0) : s_(s) {}
  double seconds() const { return s_; }
  operator builtin_interfaces::msg::Time() const {  // NOLINT: as rclcpp's conversion
    builtin_interfaces::msg::Time t;
    t.sec = static_cast<int>(s_);
    t.nanosec = static_cast<unsigned>((s_ - t.sec) * 1e9);
    return t;
  }

 private:
  double s_;
};
class Duration {
 public:
  static Duration from_seconds(double s) { return Duration(s); }
  double seconds() const { return s_; }

 private:
  explicit Duration(double s) : s_(s) {}
  double s_;
};
class Parameter {
 public:
  Parameter() = default;
  explicit Parameter(double d) : d_(d) {}
  explicit Parameter(std::vector<std::string> v) : v_(std::move(v)) {}
  double as_double() const { return d_; }
  const std::vector<std::string> &as_string_array() const { return v_; }

 private:
  double d_ = 0;
  std::vector<std::string> v_;
};
struct SystemDefaultsQoS {};
template <class T>
class Subscription {
 public:
  using SharedPtr = std::shared_ptr<Subscription>;
  std::function<void(std::shared_ptr<T>)> callback;
};
template <class T>
class Publisher {
 public:
  using SharedPtr = std::shared_ptr<Publisher>;
  std::vector<T> published;  // the stand-in records what would go on the wire
};
class Node {
 public:
  bool has_parameter(const std::string &n) const { return params_.count(n) != 0; }
  Parameter get_parameter(const std::string &n) const { return params_.at(n); }
  void set_parameter(const std::string &n, Parameter p) { params_[n] = std::move(p); }
  template <class T>
  typename Subscription<T>::SharedPtr create_subscription(
      const std::string &, SystemDefaultsQoS, std::function<void(std::shared_ptr<T>)> cb) {
    auto s = std::make_shared<Subscription<T>>();
    s->callback = std::move(cb);
    return s;
  }
  template <class T>
  typename Publisher<T>::SharedPtr create_publisher(const std::string &, SystemDefaultsQoS) {
    return std::make_shared<Publisher<T>>();
  }

 private:
  std::map<std::string, Parameter> params_;
};
}  // namespace rclcpp

namespace rclcpp_lifecycle {
struct State {};
}  // namespace rclcpp_lifecycle

namespace hardware_interface {
constexpr char HW_IF_VELOCITY[] = "velocity";
struct Handle {  // what a hardware component exports: prefix/interface and its value
  std::string name;
  double value = 0;
};
class LoanedStateInterface {
 public:
  explicit LoanedStateInterface(const Handle &h) : h_(&h) {}
  const std::string &get_name() const { return h_->name; }
  template <typename T = double>
  [[nodiscard]] std::optional<T> get_optional(unsigned int = 10) const { return h_->value; }

 private:
  const Handle *h_;
};
class LoanedCommandInterface {
 public:
  explicit LoanedCommandInterface(Handle &h) : h_(&h) {}
  const std::string &get_name() const { return h_->name; }
  template <typename T>
  [[nodiscard]] bool set_value(const T &value, unsigned int = 10) {
    h_->value = value;
    return true;
  }
  template <typename T = double>
  [[nodiscard]] std::optional<T> get_optional(unsigned int = 10) const { return h_->value; }

 private:
  Handle *h_;
};
}  // namespace hardware_interface

namespace controller_interface {
enum class return_type { OK, ERROR };
enum class CallbackReturn { SUCCESS, FAILURE, ERROR };
enum class interface_configuration_type { ALL, INDIVIDUAL, NONE };
struct InterfaceConfiguration {
  interface_configuration_type type;
  std::vector<std::string> names;
};
class ControllerInterface {
 public:
  virtual ~ControllerInterface() = default;
  virtual CallbackReturn on_init() = 0;
  virtual InterfaceConfiguration command_interface_configuration() const = 0;
  virtual InterfaceConfiguration state_interface_configuration() const = 0;
  virtual CallbackReturn on_configure(const rclcpp_lifecycle::State &) {
    return CallbackReturn::SUCCESS;
  }
  virtual CallbackReturn on_activate(const rclcpp_lifecycle::State &) {
    return CallbackReturn::SUCCESS;
  }
  virtual CallbackReturn on_deactivate(const rclcpp_lifecycle::State &) {
    return CallbackReturn::SUCCESS;
  }
  virtual return_type update(const rclcpp::Time &time, const rclcpp::Duration &period) = 0;

  std::shared_ptr<rclcpp::Node> get_node() const { return node_; }
  template <typename T>
  T auto_declare(const std::string &name, const T &default_value) {
    if (!node_->has_parameter(name)) node_->set_parameter(name, rclcpp::Parameter(default_value));
    return get_parameter_value(node_->get_parameter(name), default_value);
  }
  // the stand-in's controller manager: loans the interfaces (here: in the order given)
  void assign_interfaces(std::vector<hardware_interface::LoanedCommandInterface> c,
                         std::vector<hardware_interface::LoanedStateInterface> s) {
    command_interfaces_ = std::move(c);
    state_interfaces_ = std::move(s);
  }

 protected:
  std::vector<hardware_interface::LoanedCommandInterface> command_interfaces_;
  std::vector<hardware_interface::LoanedStateInterface> state_interfaces_;

 private:
  static double get_parameter_value(const rclcpp::Parameter &p, double) { return p.as_double(); }
  static std::vector<std::string> get_parameter_value(const rclcpp::Parameter &p,
                                                      const std::vector<std::string> &) {
    return p.as_string_array();
  }
  std::shared_ptr<rclcpp::Node> node_ = std::make_shared<rclcpp::Node>();
};
}  // namespace controller_interface

namespace realtime_tools {
template <class T>
class RealtimePublisher {
 public:
  explicit RealtimePublisher(typename rclcpp::Publisher<T>::SharedPtr pub) : pub_(pub) {}
  bool try_publish(const T &msg) {
    pub_->published.push_back(msg);
    return true;
  }

 private:
  typename rclcpp::Publisher<T>::SharedPtr pub_;
};
template <class T>
class RealtimeBuffer {
 public:
  void writeFromNonRT(const T &v) { v_ = v; }
  T *readFromRT() { return &v_; }

 private:
  T v_{};
};
}  // namespace realtime_tools

#endif  // SKIDSTEER_ROS2_CONTROL_STANDIN_HPP
