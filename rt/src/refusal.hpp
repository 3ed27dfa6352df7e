#pragma once
// How rt's set-up steps record a refusal in an RtItem (private to rt/src).

#include <cstring>
#include <string>

#include "rt/rt_setup.hpp"

namespace rt::detail {

inline std::string errno_text(int error) {
  char buffer[128];
  // GNU strerror_r returns the message (maybe not in buffer); thread-safe unlike strerror.
  return std::string(strerror_r(error, buffer, sizeof buffer));
}

inline void refuse(RtItem& item, int error, const char* hint) {
  item.state = RtState::kRefused;
  item.error = error;
  item.reason = errno_text(error);
  if (hint != nullptr && *hint != '\0') item.reason += std::string(" (") + hint + ")";
}

}  // namespace rt::detail
