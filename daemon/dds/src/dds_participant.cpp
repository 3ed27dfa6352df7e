#include "daemon/dds/dds_participant.hpp"

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>

#include "daemon/dds/dds_error.hpp"
#include "daemon/dds/dds_qos.hpp"
#include "daemon/dds/dds_security.hpp"

namespace valved {
namespace {

// Domains this process created from a configuration file, shared by its participants: deleting
// a domain deletes every participant in it, so it goes only with the last of them.
struct DomainRegistry {
  std::mutex mutex;
  struct Entry {
    dds_entity_t handle = 0;
    std::string source;
    int users = 0;
  };
  std::map<dds_domainid_t, Entry> domains;
};

DomainRegistry& registry() {
  static DomainRegistry r;
  return r;
}

}  // namespace

DdsParticipant::DdsParticipant(const DdsConfig& config) {
  const auto domain = static_cast<dds_domainid_t>(config.domain_id);
  const char* env = std::getenv("CYCLONEDDS_URI");
  if (env != nullptr && *env != '\0') {
    source_ = "CYCLONEDDS_URI";
  } else {
    std::error_code ec;
    const auto path = std::filesystem::absolute(config.config, ec);
    if (config.config.empty() || ec || !std::filesystem::is_regular_file(path, ec)) {
      throw DdsError("dds.config: Cyclone configuration '" + config.config + "' is not a file",
                     DDS_RETCODE_BAD_PARAMETER);
    }
    source_ = "file://" + path.string();
    auto& r = registry();
    std::lock_guard lock(r.mutex);
    auto& entry = r.domains[domain];
    if (entry.users == 0) {
      const dds_entity_t d = dds_create_domain(domain, source_.c_str());
      if (d < 0) throw DdsError("dds_create_domain(" + source_ + ")", d);
      entry.handle = d;
      entry.source = source_;
    } else if (entry.source != source_) {
      throw DdsError("domain " + std::to_string(domain) + " already runs with " + entry.source,
                     DDS_RETCODE_PRECONDITION_NOT_MET);
    }
    ++entry.users;
    uses_registry_ = true;
    domain_id_ = config.domain_id;
  }
  DdsQos qos;
  if (config.security.enabled) {
    try {
      qos.reset(dds_create_qos());
      apply_dds_security(qos.get(), config.security);
    } catch (...) {
      release_domain();
      throw;
    }
  }
  const dds_entity_t p = dds_create_participant(domain, qos.get(), nullptr);
  if (p < 0) {
    release_domain();
    if (config.security.enabled) {
      // Cyclone validated the identity and permissions here and logged which check failed.
      throw DdsSecurityError("dds_create_participant with DDS Security (identity " +
                                 config.security.identity_certificate + ", permissions " +
                                 config.security.permissions + "; Cyclone's log says why)",
                             p);
    }
    throw DdsError("dds_create_participant", p);
  }
  participant_ = DdsEntity(p);
  secured_ = config.security.enabled;
}

DdsParticipant::~DdsParticipant() {
  participant_.reset();
  release_domain();
}

void DdsParticipant::release_domain() noexcept {
  if (!uses_registry_) return;
  uses_registry_ = false;
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  const auto it = r.domains.find(static_cast<dds_domainid_t>(domain_id_));
  if (it != r.domains.end() && --it->second.users <= 0) {
    dds_delete(it->second.handle);
    r.domains.erase(it);
  }
}

}  // namespace valved
