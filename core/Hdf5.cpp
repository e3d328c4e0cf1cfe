#include "core/Hdf5.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <iostream>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>

namespace gavel::hdf5 {

namespace {

/// HDF5 prints its error stack to stderr unless told not to; the wrapper reports errors itself.
void quietErrorStack() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

herr_t collectDescription(unsigned, const H5E_error2_t* error, void* data) {
  auto* descriptions = static_cast<std::vector<std::string>*>(data);
  if (error != nullptr && error->desc != nullptr && error->desc[0] != '\0') {
    descriptions->emplace_back(error->desc);
  }
  return 0;
}

/// The innermost description on HDF5's error stack (the most specific one), then clears it.
std::string stackMessage() {
  std::vector<std::string> descriptions;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collectDescription, &descriptions);
  H5Eclear2(H5E_DEFAULT);
  if (descriptions.empty()) return "";
  // a failed write's description holds the time, buffer address and sizes; the system's error
  // message is what a user needs
  std::string message = descriptions.back();
  const auto error = message.find("error message = '");
  if (error != std::string::npos) {
    const auto begin = error + 17;
    const auto end = message.find('\'', begin);
    const auto colon = message.find(':');
    message = message.substr(0, colon == std::string::npos ? 0 : colon) + ": " +
              message.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
  }
  return " (HDF5: " + message + ")";
}

[[noreturn]] void fail(const std::string& what) {
  throw Error("gavel::hdf5: " + what + stackMessage());
}

/// HDF5 calls return a negative identifier or status on failure.
template <class IdOrStatus>
IdOrStatus check(IdOrStatus result, const std::string& what) {
  if (result < 0) fail(what);
  return result;
}

template <class T>
hid_t nativeType();
template <>
hid_t nativeType<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t nativeType<std::int32_t>() {
  return H5T_NATIVE_INT32;
}
template <>
hid_t nativeType<std::int64_t>() {
  return H5T_NATIVE_INT64;
}

template <class T>
const char* typeName();
template <>
const char* typeName<double>() {
  return "double";
}
template <>
const char* typeName<std::int32_t>() {
  return "int32";
}
template <>
const char* typeName<std::int64_t>() {
  return "int64";
}

using detail::Handle;

/// Variable-length UTF-8 string type.
Handle variableStringType(const std::string& what) {
  Handle type(check(H5Tcopy(H5T_C_S1), what), H5Tclose);
  check(H5Tset_size(type.get(), H5T_VARIABLE), what);
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), what);
  return type;
}

/// Link-creation properties that create missing intermediate groups.
Handle intermediateGroupsLcpl(const std::string& what) {
  Handle lcpl(check(H5Pcreate(H5P_LINK_CREATE), what), H5Pclose);
  check(H5Pset_create_intermediate_group(lcpl.get(), 1), what);
  return lcpl;
}

bool isNumericClass(H5T_class_t type_class) {
  return type_class == H5T_INTEGER || type_class == H5T_FLOAT;
}

/// Reads a string from an attribute (is_attribute) or a dataset of one element.
std::string readStringFrom(hid_t object, bool is_attribute, const std::string& what) {
  Handle file_type(check(is_attribute ? H5Aget_type(object) : H5Dget_type(object), what), H5Tclose);
  if (H5Tget_class(file_type.get()) != H5T_STRING) fail(what + ": it is not a string");
  Handle space(check(is_attribute ? H5Aget_space(object) : H5Dget_space(object), what), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) {
    fail(what + ": expected a single string");
  }
  const htri_t is_variable = H5Tis_variable_str(file_type.get());
  if (is_variable < 0) fail(what);
  if (is_variable > 0) {
    Handle memory_type = variableStringType(what);
    check(H5Tset_cset(memory_type.get(), H5Tget_cset(file_type.get())), what);
    char* buffer = nullptr;
    const herr_t status =
        is_attribute ? H5Aread(object, memory_type.get(), &buffer)
                     : H5Dread(object, memory_type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &buffer);
    check(status, what);
    std::string text = buffer != nullptr ? std::string(buffer) : std::string();
    H5free_memory(buffer);
    return text;
  }
  const std::size_t size = H5Tget_size(file_type.get());
  if (size == 0) fail(what + ": zero-size string type");
  Handle memory_type(check(H5Tcopy(H5T_C_S1), what), H5Tclose);
  check(H5Tset_size(memory_type.get(), size + 1), what);
  std::string buffer(size + 1, '\0');
  const herr_t status = is_attribute ? H5Aread(object, memory_type.get(), buffer.data())
                                     : H5Dread(object, memory_type.get(), H5S_ALL, H5S_ALL,
                                               H5P_DEFAULT, buffer.data());
  check(status, what);
  buffer.resize(buffer.find('\0') == std::string::npos ? size : buffer.find('\0'));
  // Space-padded fixed-length strings (Fortran style) keep no trailing blanks.
  if (H5Tget_strpad(file_type.get()) == H5T_STR_SPACEPAD) {
    const auto last = buffer.find_last_not_of(' ');
    buffer.resize(last == std::string::npos ? 0 : last + 1);
  }
  return buffer;
}

herr_t collectAttributeName(hid_t, const char* name, const H5A_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->emplace_back(name);
  return 0;
}

} // namespace

// ---------------------------------------------------------------------------------------------
namespace detail {

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    reset();
    _id = other._id;
    _closer = other._closer;
    other._id = -1;
  }
  return *this;
}

namespace {
bool g_close_failed = false;
}

void Handle::reset() {
  if (_id >= 0 && _closer != nullptr && _closer(_id) < 0) {
    g_close_failed = true;
    H5Eclear2(H5E_DEFAULT);
  }
  _id = -1;
}

} // namespace detail

// ---------------------------------------------------------------------------------------------
std::string Object::where() const {
  return "'" + _path + "' in " + _file;
}

std::string Object::childPath(const std::string& child) const {
  if (!child.empty() && child.front() == '/') return child;
  return _path == "/" ? "/" + child : _path + "/" + child;
}

std::string Object::where(const std::string& child) const {
  return "'" + childPath(child) + "' in " + _file;
}

bool Object::hasAttribute(const std::string& name) const {
  const htri_t exists = H5Aexists(id(), name.c_str());
  if (exists < 0) fail("cannot look up attribute '" + name + "' of " + where());
  return exists > 0;
}

std::vector<std::string> Object::attributeNames() const {
  std::vector<std::string> names;
  hsize_t index = 0;
  check(H5Aiterate2(id(), H5_INDEX_NAME, H5_ITER_INC, &index, collectAttributeName, &names),
        "cannot list the attributes of " + where());
  return names;
}

namespace {
void writeScalarAttribute(hid_t object, const std::string& name, hid_t type, const void* value,
                          const std::string& what) {
  const htri_t exists = H5Aexists(object, name.c_str());
  if (exists < 0) fail(what);
  if (exists > 0) check(H5Adelete(object, name.c_str()), what);
  Handle space(check(H5Screate(H5S_SCALAR), what), H5Sclose);
  Handle attribute(
      check(H5Acreate2(object, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), what),
      H5Aclose);
  check(H5Awrite(attribute.get(), type, value), what);
}
} // namespace

void Object::writeAttribute(const std::string& name, const std::string& value) {
  const std::string what = "cannot write string attribute '" + name + "' of " + where();
  Handle type = variableStringType(what);
  const char* text = value.c_str();
  writeScalarAttribute(id(), name, type.get(), &text, what);
}

void Object::writeAttribute(const std::string& name, const char* value) {
  writeAttribute(name, std::string(value));
}

void Object::writeAttribute(const std::string& name, std::int64_t value) {
  writeScalarAttribute(id(), name, H5T_NATIVE_INT64, &value,
                       "cannot write int64 attribute '" + name + "' of " + where());
}

void Object::writeAttribute(const std::string& name, double value) {
  writeScalarAttribute(id(), name, H5T_NATIVE_DOUBLE, &value,
                       "cannot write double attribute '" + name + "' of " + where());
}

namespace {
template <class T>
T readNumericAttribute(hid_t object, const std::string& name, const std::string& what) {
  Handle attribute(check(H5Aopen(object, name.c_str(), H5P_DEFAULT), what), H5Aclose);
  Handle type(check(H5Aget_type(attribute.get()), what), H5Tclose);
  if (!isNumericClass(H5Tget_class(type.get()))) fail(what + ": it is not a number");
  Handle space(check(H5Aget_space(attribute.get()), what), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) fail(what + ": it is not a scalar");
  T value{};
  check(H5Aread(attribute.get(), nativeType<T>(), &value), what);
  return value;
}
} // namespace

template <>
std::string Object::readAttribute<std::string>(const std::string& name) const {
  const std::string what = "cannot read string attribute '" + name + "' of " + where();
  Handle attribute(check(H5Aopen(id(), name.c_str(), H5P_DEFAULT), what), H5Aclose);
  return readStringFrom(attribute.get(), true, what);
}

template <>
std::int64_t Object::readAttribute<std::int64_t>(const std::string& name) const {
  return readNumericAttribute<std::int64_t>(
      id(), name, "cannot read integer attribute '" + name + "' of " + where());
}

template <>
double Object::readAttribute<double>(const std::string& name) const {
  return readNumericAttribute<double>(id(), name,
                                      "cannot read number attribute '" + name + "' of " + where());
}

// ---------------------------------------------------------------------------------------------
std::vector<hsize_t> Dataset::shape() const {
  const std::string what = "cannot read the shape of " + where();
  Handle space(check(H5Dget_space(id()), what), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail(what);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) check(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr), what);
  return dims;
}

hsize_t Dataset::rows() const {
  const std::vector<hsize_t> dims = shape();
  return dims.empty() ? 1 : dims.front();
}

template <class T>
std::vector<T> Dataset::read() const {
  const std::string what = "cannot read dataset " + where() + " as " + typeName<T>();
  Handle type(check(H5Dget_type(id()), what), H5Tclose);
  if (!isNumericClass(H5Tget_class(type.get()))) fail(what + ": it is not numeric");
  Handle space(check(H5Dget_space(id()), what), H5Sclose);
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  if (count < 0) fail(what);
  std::vector<T> values(static_cast<std::size_t>(count));
  if (count > 0) {
    check(H5Dread(id(), nativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), what);
  }
  return values;
}

template <class T>
std::vector<T> Dataset::readRows(hsize_t count) const {
  const std::string what = "cannot read the first " + std::to_string(count) + " rows of " +
                           where() + " as " + typeName<T>();
  Handle type(check(H5Dget_type(id()), what), H5Tclose);
  if (!isNumericClass(H5Tget_class(type.get()))) fail(what + ": it is not numeric");
  Handle file_space(check(H5Dget_space(id()), what), H5Sclose);
  if (H5Sget_simple_extent_ndims(file_space.get()) != 1) fail(what + ": it is not 1-D");
  hsize_t extent = 0;
  check(H5Sget_simple_extent_dims(file_space.get(), &extent, nullptr), what);
  if (count > extent) fail(what + ": it has only " + std::to_string(extent) + " rows");
  std::vector<T> values(static_cast<std::size_t>(count));
  if (count == 0) return values;
  const hsize_t start = 0;
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &start, nullptr, &count, nullptr),
        what);
  Handle memory_space(check(H5Screate_simple(1, &count, nullptr), what), H5Sclose);
  check(H5Dread(id(), nativeType<T>(), memory_space.get(), file_space.get(), H5P_DEFAULT,
                values.data()),
        what);
  return values;
}

std::uint64_t Dataset::storedBytes() const {
  return H5Dget_storage_size(id());
}

namespace {
/// The index of `filter` in the pipeline of the creation properties `dcpl` (-1: absent), and its
/// first parameter (for deflate the level) in *level.
int filterIndex(hid_t dcpl, H5Z_filter_t filter, unsigned* level, const std::string& what) {
  const int filters = check(H5Pget_nfilters(dcpl), what);
  for (int i = 0; i < filters; ++i) {
    unsigned flags = 0;
    std::size_t values = 1;
    unsigned value[1] = {0};
    const H5Z_filter_t id =
        H5Pget_filter2(dcpl, static_cast<unsigned>(i), &flags, &values, value, 0, nullptr, nullptr);
    if (id < 0) fail(what);
    if (id == filter) {
      if (level != nullptr) *level = values > 0 ? value[0] : 0;
      return i;
    }
  }
  return -1;
}
} // namespace

hsize_t Dataset::chunkRows() const {
  const std::string what = "cannot read the layout of " + where();
  Handle dcpl(check(H5Dget_create_plist(id()), what), H5Pclose);
  if (H5Pget_layout(dcpl.get()) != H5D_CHUNKED) return 0;
  hsize_t dims[1] = {0};
  if (check(H5Pget_chunk(dcpl.get(), 1, dims), what) != 1) return 0;
  return dims[0];
}

int Dataset::deflateLevel() const {
  const std::string what = "cannot read the filters of " + where();
  Handle dcpl(check(H5Dget_create_plist(id()), what), H5Pclose);
  unsigned level = 0;
  return filterIndex(dcpl.get(), H5Z_FILTER_DEFLATE, &level, what) >= 0 ? static_cast<int>(level)
                                                                        : 0;
}

bool Dataset::shuffled() const {
  const std::string what = "cannot read the filters of " + where();
  Handle dcpl(check(H5Dget_create_plist(id()), what), H5Pclose);
  return filterIndex(dcpl.get(), H5Z_FILTER_SHUFFLE, nullptr, what) >= 0;
}

std::string Dataset::readString() const {
  return readStringFrom(id(), false, "cannot read string dataset " + where());
}

std::string Dataset::unit() const {
  return hasAttribute("unit") ? readAttribute<std::string>("unit") : std::string();
}

// ---------------------------------------------------------------------------------------------
template <class T>
void Column<T>::append(const T* values, std::size_t count) {
  if (count == 0) return;
  const std::string what = "cannot append " + std::to_string(count) + " rows to column " + where();
  const hsize_t old_size = rows();
  const hsize_t added = count;
  const hsize_t new_size = old_size + added;
  check(H5Dset_extent(id(), &new_size), what);
  Handle file_space(check(H5Dget_space(id()), what), H5Sclose);
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &old_size, nullptr, &added, nullptr),
        what);
  Handle memory_space(check(H5Screate_simple(1, &added, nullptr), what), H5Sclose);
  check(H5Dwrite(id(), nativeType<T>(), memory_space.get(), file_space.get(), H5P_DEFAULT, values),
        what);
}

template <class T>
void Column<T>::truncate(hsize_t n) {
  check(H5Dset_extent(id(), &n),
        "cannot set column " + where() + " to " + std::to_string(n) + " rows");
}

// ---------------------------------------------------------------------------------------------
bool Group::exists(const std::string& path) const {
  if (path.empty() || path == "/" || path == ".") return true;
  // H5Lexists needs every intermediate link to exist, so walk the path one component at a time.
  std::string prefix = path.front() == '/' ? "/" : "";
  std::size_t begin = path.front() == '/' ? 1 : 0;
  while (begin < path.size()) {
    std::size_t end = path.find('/', begin);
    if (end == std::string::npos) end = path.size();
    if (end > begin) {
      if (!prefix.empty() && prefix.back() != '/') prefix += '/';
      prefix += path.substr(begin, end - begin);
      const htri_t exists = H5Lexists(id(), prefix.c_str(), H5P_DEFAULT);
      if (exists < 0) fail("cannot look up " + where(prefix));
      if (exists == 0) return false;
    }
    begin = end + 1;
  }
  return true;
}

namespace {
H5I_type_t objectType(hid_t location, const std::string& path, const std::string& what) {
  Handle object(check(H5Oopen(location, path.c_str(), H5P_DEFAULT), what), H5Oclose);
  return H5Iget_type(object.get());
}
} // namespace

bool Group::isGroup(const std::string& path) const {
  return exists(path) && objectType(id(), path, "cannot open " + where(path)) == H5I_GROUP;
}

bool Group::isDataset(const std::string& path) const {
  return exists(path) && objectType(id(), path, "cannot open " + where(path)) == H5I_DATASET;
}

std::vector<std::string> Group::members() const {
  const std::string what = "cannot list the members of " + where();
  H5G_info_t info;
  check(H5Gget_info(id(), &info), what);
  std::vector<std::string> names;
  names.reserve(static_cast<std::size_t>(info.nlinks));
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t size =
        H5Lget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (size < 0) fail(what);
    std::string name(static_cast<std::size_t>(size) + 1, '\0');
    if (H5Lget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(),
                           H5P_DEFAULT) < 0) {
      fail(what);
    }
    name.resize(static_cast<std::size_t>(size));
    names.push_back(std::move(name));
  }
  return names;
}

Group Group::createGroup(const std::string& path) {
  const std::string what = "cannot create group " + where(path);
  Handle lcpl = intermediateGroupsLcpl(what);
  Handle group(check(H5Gcreate2(id(), path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), what),
               H5Gclose);
  return Group(std::move(group), _file, childPath(path));
}

Group Group::openGroup(const std::string& path) const {
  const std::string what = "cannot open group " + where(path);
  if (!exists(path)) throw Error("gavel::hdf5: " + what + ": no such group");
  Handle group(check(H5Gopen2(id(), path.c_str(), H5P_DEFAULT), what), H5Gclose);
  return Group(std::move(group), _file, childPath(path));
}

Group Group::requireGroup(const std::string& path) {
  return exists(path) ? openGroup(path) : createGroup(path);
}

void Group::remove(const std::string& path) {
  check(H5Ldelete(id(), path.c_str(), H5P_DEFAULT), "cannot remove " + where(path));
}

Dataset Group::openDataset(const std::string& path) const {
  const std::string what = "cannot open dataset " + where(path);
  if (!exists(path)) throw Error("gavel::hdf5: " + what + ": no such dataset");
  Handle dataset(check(H5Dopen2(id(), path.c_str(), H5P_DEFAULT), what), H5Dclose);
  return Dataset(std::move(dataset), _file, childPath(path));
}

namespace {
void writeUnitAndDescription(Object& object, const std::string& unit,
                             const std::string& description) {
  object.writeAttribute("unit", unit);
  object.writeAttribute("description", description);
}
} // namespace

template <class T>
Dataset Group::writeDataset2D(const std::string& name, const T* values, hsize_t rows, hsize_t cols,
                              const std::string& unit, const std::string& description) {
  const std::string what = "cannot write " + std::string(typeName<T>()) + " dataset " +
                           where(name) + " (" + std::to_string(rows) + " x " +
                           std::to_string(cols) + ")";
  const hsize_t dims[2] = {rows, cols};
  Handle space(check(H5Screate_simple(2, dims, nullptr), what), H5Sclose);
  Handle lcpl = intermediateGroupsLcpl(what);
  Handle dataset(check(H5Dcreate2(id(), name.c_str(), nativeType<T>(), space.get(), lcpl.get(),
                                  H5P_DEFAULT, H5P_DEFAULT),
                       what),
                 H5Dclose);
  if (rows * cols > 0) {
    check(H5Dwrite(dataset.get(), nativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values), what);
  }
  Dataset result(std::move(dataset), _file, childPath(name));
  writeUnitAndDescription(result, unit, description);
  return result;
}

template <class T>
Dataset Group::writeDataset(const std::string& name, const std::vector<T>& values,
                            const std::string& unit, const std::string& description) {
  const std::string what = "cannot write " + std::string(typeName<T>()) + " dataset " +
                           where(name) + " (" + std::to_string(values.size()) + " rows)";
  const hsize_t rows = values.size();
  Handle space(check(H5Screate_simple(1, &rows, nullptr), what), H5Sclose);
  Handle lcpl = intermediateGroupsLcpl(what);
  Handle dataset(check(H5Dcreate2(id(), name.c_str(), nativeType<T>(), space.get(), lcpl.get(),
                                  H5P_DEFAULT, H5P_DEFAULT),
                       what),
                 H5Dclose);
  if (rows > 0) {
    check(H5Dwrite(dataset.get(), nativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          what);
  }
  Dataset result(std::move(dataset), _file, childPath(name));
  writeUnitAndDescription(result, unit, description);
  return result;
}

template <class T>
void Dataset::overwrite(const T* values, std::size_t count) {
  const std::string what = "cannot overwrite " + std::string(typeName<T>()) + " dataset " + where();
  hsize_t total = 1;
  for (hsize_t extent : shape()) total *= extent;
  if (total != count)
    throw Error("gavel::hdf5: " + what + ": it holds " + std::to_string(total) + " values, " +
                std::to_string(count) + " given");
  if (count > 0)
    check(H5Dwrite(id(), nativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values), what);
}

Dataset Group::writeStringDataset(const std::string& name, const std::string& text,
                                  const std::string& description) {
  const std::string what = "cannot write string dataset " + where(name);
  Handle type = variableStringType(what);
  Handle space(check(H5Screate(H5S_SCALAR), what), H5Sclose);
  Handle lcpl = intermediateGroupsLcpl(what);
  Handle dataset(check(H5Dcreate2(id(), name.c_str(), type.get(), space.get(), lcpl.get(),
                                  H5P_DEFAULT, H5P_DEFAULT),
                       what),
                 H5Dclose);
  const char* buffer = text.c_str();
  check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &buffer), what);
  Dataset result(std::move(dataset), _file, childPath(name));
  writeUnitAndDescription(result, "1", description);
  return result;
}

bool deflateAvailable() {
  if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0) return false;
  unsigned int config = 0;
  if (H5Zget_filter_info(H5Z_FILTER_DEFLATE, &config) < 0) return false;
  return (config & H5Z_FILTER_CONFIG_ENCODE_ENABLED) != 0;
}

namespace {
/// A deflate level outside 0..9 is refused.
void checkDeflateLevel(int deflate_level, const std::string& what) {
  if (deflate_level < 0 || deflate_level > 9)
    throw Error("gavel::hdf5: " + what + ": deflate_level must be in 0..9, got " +
                std::to_string(deflate_level));
}
/// Byte-shuffle and deflate at `deflate_level` (0: neither) on a chunked dataset's creation
/// properties, where the library can deflate (the run file's columns, the reduced file's).
void shuffleAndDeflate(hid_t dcpl, int deflate_level, const std::string& what) {
  checkDeflateLevel(deflate_level, what);
  if (deflate_level == 0 || !deflateAvailable()) return;
  check(H5Pset_shuffle(dcpl), what);
  check(H5Pset_deflate(dcpl, static_cast<unsigned>(deflate_level)), what);
}
} // namespace

std::uint64_t storedChunkBound(std::uint64_t bytes, int deflate_level) {
  if (deflate_level <= 0 || !deflateAvailable()) return bytes;
  return bytes + (bytes + 999) / 1000 + 13;
}

template <class T>
Column<T> Group::createColumn(const std::string& name, const std::string& unit,
                              const std::string& description, hsize_t chunk_rows,
                              int deflate_level) {
  const std::string what = "cannot create " + std::string(typeName<T>()) + " column " + where(name);
  if (chunk_rows == 0) throw Error("gavel::hdf5: " + what + ": chunk_rows must be positive");
  const hsize_t initial = 0;
  const hsize_t maximum = H5S_UNLIMITED;
  Handle space(check(H5Screate_simple(1, &initial, &maximum), what), H5Sclose);
  Handle dcpl(check(H5Pcreate(H5P_DATASET_CREATE), what), H5Pclose);
  check(H5Pset_chunk(dcpl.get(), 1, &chunk_rows), what);
  shuffleAndDeflate(dcpl.get(), deflate_level, what);
  Handle lcpl = intermediateGroupsLcpl(what);
  Handle dataset(check(H5Dcreate2(id(), name.c_str(), nativeType<T>(), space.get(), lcpl.get(),
                                  dcpl.get(), H5P_DEFAULT),
                       what),
                 H5Dclose);
  Column<T> column(std::move(dataset), _file, childPath(name));
  writeUnitAndDescription(column, unit, description);
  return column;
}

template <class T>
Column<T> Group::openColumn(const std::string& name) const {
  const std::string what = "cannot open " + std::string(typeName<T>()) + " column " + where(name);
  Dataset dataset = openDataset(name);
  Handle space(check(H5Dget_space(dataset.id()), what), H5Sclose);
  if (H5Sget_simple_extent_ndims(space.get()) != 1) fail(what + ": it is not 1-D");
  Handle dcpl(check(H5Dget_create_plist(dataset.id()), what), H5Pclose);
  if (H5Pget_layout(dcpl.get()) != H5D_CHUNKED) fail(what + ": it is not chunked/extendible");
  Handle type(check(H5Dget_type(dataset.id()), what), H5Tclose);
  if (!isNumericClass(H5Tget_class(type.get()))) fail(what + ": it is not numeric");
  return Column<T>(std::move(dataset._handle), _file, dataset.objectPath());
}

// ---------------------------------------------------------------------------------------------
namespace {
/// File access without HDF5's file locking (1.10.7+): gavel locks its run files itself
/// (core/FileLock.hpp, with flock like HDF5), and HDF5's lock on a second descriptor of the
/// same file would conflict with that lock inside one process.
Handle unlockedAccess(const std::string& what) {
  Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), what), H5Pclose);
#if H5_VERSION_GE(1, 10, 7)
  check(H5Pset_file_locking(fapl.get(), 0, 1), what);
#endif
  return fapl;
}
} // namespace

File File::create(const std::string& file_name, bool overwrite) {
  quietErrorStack();
  const std::string what = "cannot create file " + file_name;
  Handle fapl = unlockedAccess(what);
  Handle fcpl(check(H5Pcreate(H5P_FILE_CREATE), what), H5Pclose);
#if H5_VERSION_GE(1, 10, 1)
  // Space that HDF5 frees is never used again: a compressed chunk that gets rows is written to
  // new space, and the space it leaves is where the file on disk (until the metadata of the same
  // flush is written) still has that chunk. Reused in that flush for another chunk, a process
  // killed before the flush ends would leave a column whose chunk holds another column's bytes.
  // (The file then needs HDF5 1.10 or newer to read.)
  check(H5Pset_file_space_strategy(fcpl.get(), H5F_FSPACE_STRATEGY_NONE, 0, 1), what);
#endif
  Handle file(check(H5Fcreate(file_name.c_str(), overwrite ? H5F_ACC_TRUNC : H5F_ACC_EXCL,
                              fcpl.get(), fapl.get()),
                    what),
              H5Fclose);
  return File(std::move(file), file_name, "/");
}

File File::open(const std::string& file_name, Access access) {
  quietErrorStack();
  const std::string mode = access == Access::ReadOnly ? "reading" : "reading and writing";
  const std::string what = "cannot open " + file_name + " for " + mode;
  std::error_code error;
  if (!std::filesystem::exists(file_name, error)) {
    throw Error("gavel::hdf5: " + what + ": no such file");
  }
  if (!isHdf5(file_name)) throw Error("gavel::hdf5: " + what + ": it is not an HDF5 file");
  Handle fapl = unlockedAccess(what);
  Handle file(check(H5Fopen(file_name.c_str(),
                            access == Access::ReadOnly ? H5F_ACC_RDONLY : H5F_ACC_RDWR, fapl.get()),
                    what),
              H5Fclose);
  return File(std::move(file), file_name, "/");
}

bool File::isHdf5(const std::string& file_name) {
  quietErrorStack();
  std::error_code error;
  if (!std::filesystem::is_regular_file(file_name, error)) return false;
  const htri_t result = H5Fis_hdf5(file_name.c_str());
  H5Eclear2(H5E_DEFAULT);
  return result > 0;
}

void File::flush() {
  check(H5Fflush(id(), H5F_SCOPE_GLOBAL), "cannot flush " + _file);
}

void Object::copyAttributesFrom(const Object& source) {
  for (const std::string& name : source.attributeNames()) {
    const std::string what =
        "cannot copy attribute '" + name + "' of " + source.where() + " to " + where();
    Handle from(check(H5Aopen(source.id(), name.c_str(), H5P_DEFAULT), what), H5Aclose);
    Handle type(check(H5Aget_type(from.get()), what), H5Tclose);
    Handle memory_type(check(H5Tget_native_type(type.get(), H5T_DIR_DEFAULT), what), H5Tclose);
    Handle space(check(H5Aget_space(from.get()), what), H5Sclose);
    const hssize_t points = check(H5Sget_simple_extent_npoints(space.get()), what);
    const std::size_t size = check(H5Tget_size(memory_type.get()), what);
    std::vector<unsigned char> buffer(static_cast<std::size_t>(points) * size);
    check(H5Aread(from.get(), memory_type.get(), buffer.data()), what);
    const htri_t exists = H5Aexists(id(), name.c_str());
    if (exists < 0) fail(what);
    if (exists > 0) check(H5Adelete(id(), name.c_str()), what);
    Handle to(
        check(H5Acreate2(id(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
              what),
        H5Aclose);
    const herr_t written = H5Awrite(to.get(), memory_type.get(), buffer.data());
    // variable-length data (strings) were allocated by HDF5 in the read
    if (H5Tdetect_class(memory_type.get(), H5T_VLEN) > 0 ||
        H5Tis_variable_str(memory_type.get()) > 0)
      H5Dvlen_reclaim(memory_type.get(), space.get(), H5P_DEFAULT, buffer.data());
    check(written, what);
  }
}

void Group::copyMember(const Group& source, const std::string& path) {
  check(H5Ocopy(source.id(), path.c_str(), id(), path.c_str(), H5P_DEFAULT, H5P_DEFAULT),
        "cannot copy " + source.where(path) + " to " + where(path));
}

Dataset Group::writeEveryNth(const Dataset& source, const std::string& name, hsize_t stride,
                             int deflate_level) {
  const std::string what = "cannot copy every " + std::to_string(stride) + "th row of '" +
                           source.objectPath() + "' in " + source.fileName() + " to " + where(name);
  if (stride == 0) throw Error("gavel::hdf5: " + what + ": the stride must be positive");
  checkDeflateLevel(deflate_level, what);
  if (source.shape().size() != 1) throw Error("gavel::hdf5: " + what + ": it is not 1-D");
  const hsize_t rows = source.rows();
  const hsize_t count = rows == 0 ? 0 : (rows - 1) / stride + 1;
  Handle type(check(H5Dget_type(source.id()), what), H5Tclose);
  Handle memory_type(check(H5Tget_native_type(type.get(), H5T_DIR_DEFAULT), what), H5Tclose);
  const std::size_t size = check(H5Tget_size(memory_type.get()), what);
  if (H5Tdetect_class(memory_type.get(), H5T_VLEN) > 0 || H5Tis_variable_str(memory_type.get()) > 0)
    throw Error("gavel::hdf5: " + what + ": variable-length elements are not supported");
  std::vector<unsigned char> buffer(static_cast<std::size_t>(count) * size);
  Handle file_space(check(H5Dget_space(source.id()), what), H5Sclose);
  const hsize_t start = 0;
  Handle memory_space(check(H5Screate_simple(1, &count, nullptr), what), H5Sclose);
  if (count > 0) {
    check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &start, &stride, &count, nullptr),
          what);
    check(H5Dread(source.id(), memory_type.get(), memory_space.get(), file_space.get(), H5P_DEFAULT,
                  buffer.data()),
          what);
  }
  // deflated: chunks of at most 65536 rows, byte-shuffled (an empty dataset cannot be chunked)
  Handle dcpl(check(H5Pcreate(H5P_DATASET_CREATE), what), H5Pclose);
  if (deflate_level > 0 && count > 0 && deflateAvailable()) {
    const hsize_t chunk_rows = std::min<hsize_t>(count, 65536);
    check(H5Pset_chunk(dcpl.get(), 1, &chunk_rows), what);
    shuffleAndDeflate(dcpl.get(), deflate_level, what);
  }
  Handle target(check(H5Dcreate2(id(), name.c_str(), type.get(), memory_space.get(), H5P_DEFAULT,
                                 dcpl.get(), H5P_DEFAULT),
                      what),
                H5Dclose);
  if (count > 0)
    check(H5Dwrite(target.get(), memory_type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()),
          what);
  Dataset result(std::move(target), _file, childPath(name));
  result.copyAttributesFrom(source);
  return result;
}

void File::close() {
  if (!_handle.valid()) return;
  if (H5Fclose(_handle.release()) < 0) {
    detail::g_close_failed = true;
    fail("cannot close " + _file);
  }
}

namespace {
/// Room for metadata HDF5 allocates during a flush (object headers, B-tree nodes, heaps).
constexpr std::uint64_t kReserveMargin = 1u << 20;

int descriptorOf(hid_t file, const std::string& what) {
  void* handle = nullptr;
  check(H5Fget_vfd_handle(file, H5P_DEFAULT, &handle), what);
  if (handle == nullptr) fail(what + ": no file descriptor");
  return *static_cast<int*>(handle);
}
} // namespace

void File::reserve(std::uint64_t bytes) {
  const std::string what = "cannot reserve space in " + _file;
  haddr_t eoa = 0;
  check(H5Fget_eoa(id(), &eoa), what);
  const int fd = descriptorOf(id(), what);
  struct stat status;
  if (::fstat(fd, &status) != 0) fail(what);
  const auto want = static_cast<off_t>(eoa + bytes + kReserveMargin);
  if (status.st_size >= want) return;
  const int error = ::posix_fallocate(fd, status.st_size, want - status.st_size);
  if (error != 0) {
    // give back what was allocated; the file keeps the bytes HDF5 wrote
    if (::ftruncate(fd, std::max<off_t>(status.st_size, static_cast<off_t>(eoa))) != 0) {
    }
    throw Error("gavel::hdf5: no room to write " + std::to_string(bytes) + " more bytes to " +
                _file + " (" + std::strerror(error) + ")");
  }
}

void File::trimReserve() {
  const std::string what = "cannot trim " + _file;
  haddr_t eoa = 0;
  check(H5Fget_eoa(id(), &eoa), what);
  const int fd = descriptorOf(id(), what);
  struct stat status;
  if (::fstat(fd, &status) == 0 && status.st_size > static_cast<off_t>(eoa))
    if (::ftruncate(fd, static_cast<off_t>(eoa)) != 0) fail(what);
}

bool closeFailed() {
  return detail::g_close_failed;
}

int exitStatus(int status) {
  if (!detail::g_close_failed) return status;
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  std::_Exit(status);
}

// ---------------------------------------------------------------------------------------------
#define GAVEL_HDF5_INSTANTIATE(T)                                                                  \
  template std::vector<T> Dataset::read<T>() const;                                                \
  template std::vector<T> Dataset::readRows<T>(hsize_t) const;                                     \
  template void Dataset::overwrite<T>(const T*, std::size_t);                                      \
  template Dataset Group::writeDataset<T>(const std::string&, const std::vector<T>&,               \
                                          const std::string&, const std::string&);                 \
  template Dataset Group::writeDataset2D<T>(const std::string&, const T*, hsize_t, hsize_t,        \
                                            const std::string&, const std::string&);               \
  template Column<T> Group::createColumn<T>(const std::string&, const std::string&,                \
                                            const std::string&, hsize_t, int);                     \
  template Column<T> Group::openColumn<T>(const std::string&) const;                               \
  template class Column<T>;

GAVEL_HDF5_INSTANTIATE(double)
GAVEL_HDF5_INSTANTIATE(std::int32_t)
GAVEL_HDF5_INSTANTIATE(std::int64_t)
#undef GAVEL_HDF5_INSTANTIATE

} // namespace gavel::hdf5
