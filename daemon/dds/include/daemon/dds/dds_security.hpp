#pragma once
/// OMG DDS Security for valved's participants: Cyclone's builtin plugins (PKI-DH authentication,
/// permissions-based access control, AES-GCM cryptography) configured through the participant's
/// QoS properties ("dds.sec.*"), from the documents named in dds.security of the configuration.

#include <string>

#include <dds/dds.h>

#include "daemon/config/config.hpp"
#include "daemon/dds/dds_error.hpp"

namespace valved {

/// Security is enabled but cannot be set up: the plugins are missing, or Cyclone refused the
/// identity or the permissions (its log on stderr says which check failed).
class DdsSecurityError : public DdsError {
 public:
  using DdsError::DdsError;
};

/// The folder with libdds_security_auth.so, _ac.so and _crypto.so: config.plugin_dir when set,
/// else the folder of the libddsc this process runs with, or Debian's private folder below it
/// (libddsc0debian/). Throws DdsSecurityError naming every place it looked.
std::string dds_security_plugin_dir(const DdsSecurityConfig& config);

/// Adds the DDS Security properties (plugins, identity, permissions, governance) to qos.
/// Throws DdsSecurityError when the plugins are not found.
void apply_dds_security(dds_qos_t* qos, const DdsSecurityConfig& config);

}  // namespace valved
