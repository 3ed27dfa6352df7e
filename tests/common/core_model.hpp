#pragma once
// What a test of the control core or its planner starts from: the config, robot model and core
// parameters of the shipped etc/valved.yaml, and the arms at Baxter's neutral posture.

#include <string>

#include <Eigen/Core>

#include "daemon/config/config.hpp"
#include "daemon/config/core_params.hpp"
#include "daemon/config/robot_loader.hpp"
#include "fsm/core_params.hpp"
#include "kinematics/arm.hpp"
#include "kinematics/head.hpp"
#include "kinematics/robot_description.hpp"

namespace testing_support {

struct CoreModel {
  CoreModel()
      : config(valved::load_config(std::string(VALVED_SOURCE_DIR) + "/etc/valved.yaml")),
        robot(valved::load_robot(config)),
        left(robot.arm(kinematics::Side::kLeft)),
        right(robot.arm(kinematics::Side::kRight)),
        head(robot.head),
        params(valved::to_core_params(config)),
        neutral(Eigen::Map<const kinematics::JointVector>(robot.neutral.data())) {}

  valved::Config config;
  kinematics::RobotDescription robot;
  kinematics::Arm left, right;
  kinematics::Head head;
  fsm::CoreParams params;
  kinematics::JointVector neutral;
};

}  // namespace testing_support
