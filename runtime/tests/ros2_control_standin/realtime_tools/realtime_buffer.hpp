// stand-in (runtime/tests/ros2_control_standin/standin.hpp), NOT the ROS 2 header of this name
#include "../standin.hpp"
