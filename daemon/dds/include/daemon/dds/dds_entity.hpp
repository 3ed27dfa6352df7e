#pragma once
/// RAII ownership of one Cyclone entity handle (participant, topic, reader, writer, waitset,
/// condition): deleted, with its children, when the owner goes. Move-only.

#include <utility>

#include <dds/dds.h>

namespace valved {

class DdsEntity {
 public:
  DdsEntity() = default;
  /// Takes ownership of a valid handle (> 0).
  explicit DdsEntity(dds_entity_t handle) noexcept : handle_(handle) {}
  ~DdsEntity() { reset(); }
  DdsEntity(DdsEntity&& o) noexcept : handle_(std::exchange(o.handle_, 0)) {}
  DdsEntity& operator=(DdsEntity&& o) noexcept {
    if (this != &o) {
      reset();
      handle_ = std::exchange(o.handle_, 0);
    }
    return *this;
  }
  DdsEntity(const DdsEntity&) = delete;
  DdsEntity& operator=(const DdsEntity&) = delete;

  dds_entity_t get() const noexcept { return handle_; }
  explicit operator bool() const noexcept { return handle_ > 0; }
  void reset() noexcept {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = 0;
  }

 private:
  dds_entity_t handle_ = 0;
};

}  // namespace valved
