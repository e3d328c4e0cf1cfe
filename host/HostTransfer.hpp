#pragma once
/// \file HostTransfer.hpp
/// The one way device arrays travel to and from host vectors. A field binds a View to the host
/// vectors that hold it: `columns(view, x, y)` keeps column c of a rank-2 View (or a rank-1 View)
/// in its own vector, `rows(view, v)` keeps a rank-2 View row-major in one vector. A list of
/// fields (a std::tuple) is copied by copyToHost or copyToDevice, one deep_copy per View; the
/// owners of the state (DeviceState, the checkpoint) only say which View goes where.
#include "core/Error.hpp"
#include <Kokkos_Core.hpp>
#include <array>
#include <cstddef>
#include <string>
#include <tuple>
#include <vector>

namespace gavel::host {

/// A View (rank 1, or rank 2 with `Columns` columns) and one host vector per column. `Vector`
/// is std::vector<T> (copied both ways) or std::vector<T> const (to the device only).
template <class ViewType, class Vector, std::size_t Columns>
struct ColumnField {
  ViewType view;
  std::array<Vector*, Columns> host;

  template <class Mirror>
  void read(const Mirror& m) const {
    const std::size_t n = m.extent(0);
    for (std::size_t c = 0; c < Columns; ++c) host[c]->resize(n);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < Columns; ++c) (*host[c])[i] = at(m, i, c);
  }

  template <class Mirror>
  void write(const Mirror& m) const {
    const std::size_t n = m.extent(0);
    for (std::size_t c = 0; c < Columns; ++c)
      if (host[c]->size() != n)
        throw Error("gavel::HostTransfer: '" + view.label() + "' needs " + std::to_string(n) +
                    " values per column, got " + std::to_string(host[c]->size()));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < Columns; ++c) at(m, i, c) = (*host[c])[i];
  }

private:
  template <class Mirror>
  static auto& at(const Mirror& m, std::size_t i, std::size_t c) {
    if constexpr (ViewType::rank == 1) {
      (void)c;
      return m(i);
    } else {
      return m(i, c);
    }
  }
};

/// A rank-2 View and one host vector that holds it row-major (extent(0) x extent(1)).
template <class ViewType, class Vector>
struct RowField {
  ViewType view;
  Vector* host;

  template <class Mirror>
  void read(const Mirror& m) const {
    const std::size_t n = m.extent(0), width = m.extent(1);
    host->resize(n * width);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < width; ++k) (*host)[i * width + k] = m(i, k);
  }

  template <class Mirror>
  void write(const Mirror& m) const {
    const std::size_t n = m.extent(0), width = m.extent(1);
    if (host->size() != n * width)
      throw Error("gavel::HostTransfer: '" + view.label() + "' needs " + std::to_string(n * width) +
                  " values, got " + std::to_string(host->size()));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < width; ++k) m(i, k) = (*host)[i * width + k];
  }
};

/// Binds `view` to one host vector per column (one vector for a rank-1 View).
template <class ViewType, class Vector, class... More>
ColumnField<ViewType, Vector, 1 + sizeof...(More)> columns(const ViewType& view, Vector& first,
                                                           More&... more) {
  static_assert(ViewType::rank == 1 || ViewType::rank == 2, "columns: rank-1 or rank-2 Views");
  static_assert(ViewType::rank == 2 || sizeof...(More) == 0, "columns: one vector for rank 1");
  return {view, {&first, &more...}};
}

/// Binds a rank-2 `view` to one host vector, row-major.
template <class ViewType, class Vector>
RowField<ViewType, Vector> rows(const ViewType& view, Vector& host) {
  static_assert(ViewType::rank == 2, "rows: rank-2 Views");
  return {view, &host};
}

/// Copies every field of `fields` (a std::tuple of columns()/rows()) from its View to its host
/// vectors, resizing them.
template <class Fields>
void copyToHost(const Fields& fields) {
  std::apply(
      [](const auto&... field) {
        (field.read(Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), field.view)), ...);
      },
      fields);
}

/// Copies every field of `fields` from its host vectors to its View; each vector must hold as
/// many values as the View.
template <class Fields>
void copyToDevice(const Fields& fields) {
  std::apply(
      [](const auto&... field) {
        (
            [&field] {
              auto mirror = Kokkos::create_mirror_view(field.view);
              field.write(mirror);
              Kokkos::deep_copy(field.view, mirror);
            }(),
            ...);
      },
      fields);
}

} // namespace gavel::host
