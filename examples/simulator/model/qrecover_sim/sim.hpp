// The simulator model in one include.
#pragma once

#include <qrecover/robot/command_latency.hpp>
#include "qrecover_sim/damage.hpp"
#include "qrecover_sim/diff_drive.hpp"
#include "qrecover_sim/gaussian.hpp"
#include "qrecover_sim/sim_robot.hpp"
