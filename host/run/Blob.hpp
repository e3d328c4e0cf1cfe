#pragma once
/// \file Blob.hpp
/// The run file's stored forms shared by its writer (host/run/RunFile.cpp) and the checkpoint
/// reader (host/run/Checkpoint.cpp): a 1-D dataset written in place, a trivially copyable struct
/// stored as raw bytes (int64 words with an attribute `bytes`, refused when this build's size
/// differs), and a dataset read back with its length checked.
#include "core/Error.hpp"
#include "core/Hdf5.hpp"
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace gavel::host::detail {

/// Writes a dataset in place when it exists with the same size, else (re)creates it.
template <class T>
void put(hdf5::Group& g, const std::string& name, const std::vector<T>& values, const char* unit,
         const char* description) {
  if (g.isDataset(name)) {
    auto d = g.openDataset(name);
    hsize_t total = 1;
    for (hsize_t e : d.shape()) total *= e;
    if (total == values.size() && d.shape().size() == 1) {
      d.overwrite(values.data(), values.size());
      return;
    }
    g.remove(name);
  }
  g.writeDataset(name, values, unit, description);
}

template <class T>
void putBlob(hdf5::Group& g, const std::string& name, T const& value, const char* description) {
  static_assert(std::is_trivially_copyable<T>::value, "blob");
  std::vector<std::int64_t> words((sizeof(T) + 7) / 8, 0);
  std::memcpy(words.data(), &value, sizeof(T));
  put(g, name, words, "1", description);
  g.openDataset(name).writeAttribute("bytes", static_cast<std::int64_t>(sizeof(T)));
}

template <class T>
T getBlob(const hdf5::Group& g, const std::string& name) {
  auto d = g.openDataset(name);
  const auto bytes = d.readAttribute<std::int64_t>("bytes");
  if (bytes != static_cast<std::int64_t>(sizeof(T)))
    throw Error("gavel::RunFile: checkpoint entry '" + name + "' in " + g.fileName() + " has " +
                std::to_string(bytes) + " bytes, this build expects " + std::to_string(sizeof(T)) +
                " (written by another gavel version; resume it with that version)");
  const auto words = d.read<std::int64_t>();
  T value;
  std::memcpy(static_cast<void*>(&value), words.data(), sizeof(T));
  return value;
}

template <class T>
std::vector<T> getVector(const hdf5::Group& g, const std::string& name, std::size_t expected) {
  auto v = g.openDataset(name).read<T>();
  if (v.size() != expected)
    throw Error("gavel::RunFile: checkpoint dataset '" + name + "' in " + g.fileName() + " holds " +
                std::to_string(v.size()) + " values, expected " + std::to_string(expected));
  return v;
}

} // namespace gavel::host::detail
