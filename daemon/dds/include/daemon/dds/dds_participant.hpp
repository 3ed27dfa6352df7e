#pragma once
/// A domain participant that never runs with Cyclone's default configuration (which picks the
/// external interface and multicasts): the XML named by DdsConfig::config (the loopback one in
/// etc/) is used unless CYCLONEDDS_URI is already set, in which case the caller chose it.
/// With config.security enabled it carries the DDS Security properties (dds_security.hpp).

#include <string>

#include "daemon/config/config.hpp"
#include "daemon/dds/dds_entity.hpp"

namespace valved {

class DdsParticipant {
 public:
  /// Creates the participant on config.domain_id. Throws DdsError (bad XML, no such file,
  /// domain already created with another configuration), DdsSecurityError (plugins missing,
  /// identity or permissions refused).
  explicit DdsParticipant(const DdsConfig& config);
  ~DdsParticipant();
  DdsParticipant(const DdsParticipant&) = delete;
  DdsParticipant& operator=(const DdsParticipant&) = delete;
  dds_entity_t get() const noexcept { return participant_.get(); }
  /// Where the Cyclone configuration came from ("CYCLONEDDS_URI" or the file's URI).
  const std::string& config_source() const noexcept { return source_; }
  /// True when it runs with DDS Security (config.security.enabled): it talks only to
  /// authenticated participants that its governance and permissions allow.
  bool secured() const noexcept { return secured_; }

 private:
  void release_domain() noexcept;
  int domain_id_ = 0;
  bool uses_registry_ = false;  // the domain was created here from the file
  DdsEntity participant_;
  std::string source_;
  bool secured_ = false;
};

}  // namespace valved
