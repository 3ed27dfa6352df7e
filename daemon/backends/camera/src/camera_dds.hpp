#pragma once
// The QoS and topic set-up the camera topics share (private to valved::dds_camera).

#include <string>

#include <dds/dds.h>

#include "daemon/dds/dds_entity.hpp"
#include "daemon/dds/dds_qos.hpp"

namespace valved::camera_dds {

/// Images: reliable (ros1_bridge's and ROS 2's default), keep-last 1 (only the newest frame
/// matters), volatile, XCDR1 as ROS 2 types are.
DdsQos image_qos();
/// Camera requests: reliable, keep-last 1, transient-local, XCDR1.
DdsQos request_qos();
/// The topic `name` of that type on the participant (default topic QoS: readers and writers
/// carry theirs). Throws DdsError naming the topic.
DdsEntity topic(dds_entity_t participant, const dds_topic_descriptor_t& type, const std::string& name);

}  // namespace valved::camera_dds
