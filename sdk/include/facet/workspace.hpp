// facet/workspace.hpp — per-thread scratch memory for the per-frame jobs.
//
// EvaluateJob and SynthesizeJob never allocate: they use a caller-owned workspace of at least
// Avatar::workspace_bytes() bytes, aligned to kWorkspaceAlignment. One workspace per thread (jobs
// write into it); the Avatar itself is shared. facet::Workspace is a convenience owner; any buffer
// of the right size and alignment works.
//
//   facet::Workspace ws(avatar);                 // allocates once, here
//   facet::SynthesizeJob job;
//   job.workspace = ws.bytes();
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "facet/span.hpp"

namespace facet {

class Avatar;

constexpr size_t kWorkspaceAlignment = 64;

class Workspace {
 public:
  Workspace() = default;
  // Allocates avatar.workspace_bytes() bytes (aligned). Thread safety: the object is per-thread.
  explicit Workspace(const Avatar& avatar);
  ~Workspace();
  Workspace(Workspace&&) noexcept;
  Workspace& operator=(Workspace&&) noexcept;
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  Span<std::byte> bytes() const { return Span<std::byte>(data_, size_); }

 private:
  std::byte* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace facet
