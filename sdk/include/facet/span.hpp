// facet/span.hpp — a minimal non-owning view of a contiguous array (C++17 has no std::span).
//
// Every per-frame job of the runtime takes its inputs and caller-owned outputs as Spans; the job
// checks each span's size against what the avatar needs and never resizes or allocates.
//
//   std::vector<float> vertices(3 * avatar.vertex_count());
//   job.model_vertices = facet::Span<float>(vertices);          // from any .data()/.size() container
//   float shape[16]; job.shape = facet::Span<const float>(shape, avatar.shape_mode_count());
#pragma once

#include <cstddef>
#include <type_traits>
#include <utility>

namespace facet {

template <class T>
struct Span {
  T* data = nullptr;
  size_t size = 0;

  constexpr Span() = default;
  constexpr Span(T* d, size_t n) : data(d), size(n) {}
  template <size_t N>
  constexpr Span(T (&array)[N]) : data(array), size(N) {}  // NOLINT: implicit by design
  // From std::vector, std::array, std::string ... (anything with data() and size() of a compatible
  // element type). The container must outlive the span.
  template <class C, class = std::enable_if_t<std::is_convertible_v<
                         decltype(std::declval<C&>().data()), T*>>>
  constexpr Span(C& c) : data(c.data()), size(c.size()) {}  // NOLINT: implicit by design
  // Span<T> converts to Span<const T>.
  template <class U, class = std::enable_if_t<std::is_same_v<const U, T> && !std::is_same_v<U, T>>>
  constexpr Span(Span<U> other) : data(other.data), size(other.size) {}  // NOLINT

  constexpr bool empty() const { return size == 0; }
  constexpr T& operator[](size_t i) const { return data[i]; }
  constexpr T* begin() const { return data; }
  constexpr T* end() const { return data + size; }
};

}  // namespace facet
