// The core: everything but file I/O, which is opt-in through qrecover/io.hpp.
#pragma once

#include "qrecover/version.hpp"

#include "qrecover/dimension.hpp"
#include "qrecover/error.hpp"
#include "qrecover/random.hpp"

#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/arc.hpp"
#include "qrecover/geometry/combined_angle.hpp"
#include "qrecover/geometry/lap_path.hpp"
#include "qrecover/geometry/named_routes.hpp"
#include "qrecover/geometry/path.hpp"
#include "qrecover/geometry/path_piece.hpp"
#include "qrecover/geometry/pose.hpp"
#include "qrecover/geometry/route.hpp"

#include "qrecover/state/edge_binner.hpp"
#include "qrecover/state/observation.hpp"
#include "qrecover/state/product_binner.hpp"
#include "qrecover/state/state_encoder.hpp"
#include "qrecover/state/uniform_binner.hpp"

#include "qrecover/action/action_set.hpp"

#include "qrecover/table/q_table.hpp"

#include "qrecover/learning/learning_rate.hpp"
#include "qrecover/learning/q_learner.hpp"
#include "qrecover/learning/reward.hpp"

#include "qrecover/explore/explorers.hpp"

#include "qrecover/robot/command_latency.hpp"
#include "qrecover/robot/pose_fix.hpp"
#include "qrecover/robot/pose_fusion.hpp"
#include "qrecover/robot/recovery_guard.hpp"
#include "qrecover/robot/robot_io.hpp"
#include "qrecover/robot/route_driver.hpp"
#include "qrecover/robot/turn_in_place.hpp"

#include "qrecover/training/episode_record.hpp"
#include "qrecover/training/session.hpp"
#include "qrecover/training/trainer.hpp"

#include "qrecover/training/statistics.hpp"

#include "qrecover/config/learner_config.hpp"
#include "qrecover/config/presets.hpp"
#include "qrecover/config/seed_trainers.hpp"
#include "qrecover/config/with_trainer.hpp"
