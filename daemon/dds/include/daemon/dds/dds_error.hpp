#pragma once
/// Errors of the DDS layer. Set-up (participant, topics, endpoints) throws DdsError naming the
/// call and Cyclone's return code; operations that run every period (write, take, wait) return
/// their outcome as a value instead.

#include <stdexcept>
#include <string>

#include <dds/dds.h>

namespace valved {

class DdsError : public std::runtime_error {
 public:
  DdsError(const std::string& what, dds_return_t code)
      : std::runtime_error(what + ": " + dds_strretcode(code)), code_(code) {}
  /// Cyclone's return code (DDS_RETCODE_*).
  dds_return_t code() const noexcept { return code_; }

 private:
  dds_return_t code_;
};

/// Throws DdsError(what) when a Cyclone call returned a negative value; passes it through otherwise.
inline dds_return_t dds_check(dds_return_t rc, const char* what) {
  if (rc < 0) throw DdsError(what, rc);
  return rc;
}

}  // namespace valved
