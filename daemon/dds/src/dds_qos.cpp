#include "daemon/dds/dds_qos.hpp"

namespace valved {

DdsQos make_qos(DdsTopicKind kind) {
  DdsQos q(dds_create_qos());
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  switch (kind) {
    case DdsTopicKind::kStatus:
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
      break;
    case DdsTopicKind::kEvent:
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 64);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      break;
    case DdsTopicKind::kCommand:
    case DdsTopicKind::kAck:
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      break;
    case DdsTopicKind::kRos: {
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      // ROS 2 (rmw_cyclonedds) speaks XCDR1 for its final, keyless types.
      const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
      dds_qset_data_representation(q.get(), 1, &xcdr1);
      break;
    }
  }
  return q;
}

}  // namespace valved
