cmake_minimum_required(VERSION 3.8)
project(signbot_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/SignScore.msg"
  "msg/Status.msg"
  "srv/PerformSign.srv"
  "srv/ListSigns.srv"
  "action/Perform.action"
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
