# control/: pure algorithms (kinematics, filters, teleop mapping, IK, limits, servo plant model).
# Depends on Eigen only: no I/O, no allocation after construction.
teleop_add_library(NAME teleop_control DIR ${CMAKE_CURRENT_SOURCE_DIR}/src
                   PUBLIC_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
                   DEPS Eigen3::Eigen)
add_library(teleop::control ALIAS teleop_control)
