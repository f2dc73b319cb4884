#pragma once
// The two shipped robot models, identical to config/robots/*.yaml (a daemon test compares them).
#include "teleop/control/chain_description.hpp"

namespace teleop::control::robots {

/// PUMA-560-like 6R arm with a spherical wrist (Corke's standard-DH PUMA 560 dimensions) and a
/// 0.10 m tool along z6. Matches config/robots/puma560_like.yaml.
ChainDescription puma560_like();

/// Puncture-style arm: four revolute joints position and point the needle, joint 5 rolls it about
/// its axis and joint 6 (prismatic) inserts it along the same axis. Matches
/// config/robots/puncture_arm.yaml.
ChainDescription puncture_arm();

}  // namespace teleop::control::robots
