#include "camera_dds.hpp"

#include "daemon/dds/dds_error.hpp"

namespace valved::camera_dds {

namespace {

DdsQos ros_qos(dds_durability_kind_t durability) {
  DdsQos q(dds_create_qos());
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(q.get(), durability);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q.get(), 1, &xcdr1);
  return q;
}

}  // namespace

DdsQos image_qos() {
  return ros_qos(DDS_DURABILITY_VOLATILE);
}

DdsQos request_qos() {
  return ros_qos(DDS_DURABILITY_TRANSIENT_LOCAL);
}

DdsEntity topic(dds_entity_t participant, const dds_topic_descriptor_t& type, const std::string& name) {
  const dds_entity_t t = dds_create_topic(participant, &type, name.c_str(), nullptr, nullptr);
  if (t < 0) throw DdsError("dds_create_topic(" + name + ")", t);
  return DdsEntity(t);
}

}  // namespace valved::camera_dds
