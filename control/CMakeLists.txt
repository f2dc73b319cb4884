# control/: pure algorithms (kinematics, filters, teleop mapping, IK, limits, servo plant model).
# Depends on Eigen only: no I/O, no allocation after construction.
#
# control/core/ is the project's vocabulary, the innermost library (teleop_core, namespace teleop):
# the exception base, enum name tables, number text, field issues and the fixed-size Eigen types.
# Every module uses it; it depends on Eigen and the standard library only. It sits inside control/
# because the top level of the tree is fixed; it is a library of its own so that hal/, the tools
# and teleopctl use the vocabulary without depending on the control law.
teleop_add_library(NAME teleop_core DIR ${CMAKE_CURRENT_SOURCE_DIR}/core/src
                   PUBLIC_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/core/include DEPS Eigen3::Eigen)
add_library(teleop::core ALIAS teleop_core)

teleop_add_library(NAME teleop_control DIR ${CMAKE_CURRENT_SOURCE_DIR}/src
                   PUBLIC_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
                   DEPS Eigen3::Eigen teleop_core)
add_library(teleop::control ALIAS teleop_control)
