# A ROS 2 interface package (colcon build in a ROS 2 workspace): not part of snapplan's own
# build, which has no ROS 2. docs/ros2.md says what is verified without ROS 2 and what is not.
cmake_minimum_required(VERSION 3.8)
project(snapplan_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME} "srv/PlanTrajectory.srv")
ament_package()
