# control/: pure algorithms (kinematics, filters, teleop mapping, IK, limits, servo plant model).
# Depends on Eigen only: no I/O, no allocation after construction.
# teleop_error: the header-only base of every teleopd exception (teleop/control/error.hpp), for
# the modules that do not link control/ (hal io and can, teleopctl).
add_library(teleop_error INTERFACE)
target_include_directories(teleop_error INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
add_library(teleop::error ALIAS teleop_error)

teleop_add_library(NAME teleop_control DIR ${CMAKE_CURRENT_SOURCE_DIR}/src
                   PUBLIC_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
                   DEPS Eigen3::Eigen teleop_error)
add_library(teleop::control ALIAS teleop_control)
