#include "dem/io/hdf5_file.hpp"

#include <hdf5.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <limits>
#include <sstream>
#include <thread>
#include <type_traits>

namespace dem::io {

void hdf5_no_cleanup_at_exit() {
  H5dont_atexit();
}

bool hdf5_is_thread_safe() {
  hbool_t safe = 0;
  return H5is_library_threadsafe(&safe) >= 0 && safe;
}

static_assert(std::is_same_v<hid_t, std::int64_t>, "detail::Id stores hid_t as int64_t (HDF5 >= 1.10)");
static_assert(std::is_same_v<herr_t, int>, "detail::Id::Closer returns herr_t as int");

Hdf5Error::Hdf5Error(const std::string& file, const std::string& object, const std::string& what)
    : std::runtime_error(file + (object.empty() ? "" : ": " + object) + ": " + what), file_(file),
      object_(object) {}

namespace {

// Switches HDF5's automatic error printing off for one call and restores the caller's setting:
// our errors are reported by exception, and the setting is per-thread library state we must not
// change for good.
class Silence {
public:
  Silence() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~Silence() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  Silence(const Silence&) = delete;
  Silence& operator=(const Silence&) = delete;

private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// Keeps the innermost description: the root cause ("name already exists"), where the outer
// ones only restate which API call failed.
herr_t collect_error(unsigned n, const H5E_error2_t* e, void* out) {
  if (n == 0 && e->desc) *static_cast<std::string*>(out) = e->desc;
  return 0;
}

// HDF5's own account of the failure, then a clean stack.
std::string hdf5_detail() {
  std::string s;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_error, &s);
  H5Eclear2(H5E_DEFAULT);
  for (char& c : s)
    if (c == '\n') c = ' ';
  return s.empty() ? "" : " (HDF5: " + s + ")";
}

[[noreturn]] void fail(const std::string& file, const std::string& path, const std::string& what) {
  throw Hdf5Error(file, path, what + hdf5_detail());
}

std::int64_t check(hid_t id, const std::string& file, const std::string& path, const char* what) {
  if (id < 0) fail(file, path, what);
  return id;
}

void check(herr_t rc, const std::string& file, const std::string& path, const char* what) {
  if (rc < 0) fail(file, path, what);
}

detail::Id attribute_id(hid_t id) {
  return {id, H5Aclose};
}
detail::Id space_id(hid_t id) {
  return {id, H5Sclose};
}
detail::Id type_id(hid_t id) {
  return {id, H5Tclose};
}
detail::Id plist_id(hid_t id) {
  return {id, H5Pclose};
}

template <class T> hid_t memory_type() {
  if constexpr (std::is_same_v<T, double>)
    return H5T_NATIVE_DOUBLE;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return H5T_NATIVE_INT32;
  else
    return H5T_NATIVE_INT64;
}

template <class T> constexpr ElementType element_of() {
  if constexpr (std::is_same_v<T, double>)
    return ElementType::float64;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return ElementType::int32;
  else
    return ElementType::int64;
}

hid_t file_type(ElementType t) {
  switch (t) {
  case ElementType::float64:
    return H5T_IEEE_F64LE;
  case ElementType::int32:
    return H5T_STD_I32LE;
  case ElementType::int64:
    return H5T_STD_I64LE;
  }
  return -1;
}

const char* type_name(ElementType t) {
  switch (t) {
  case ElementType::float64:
    return "float64";
  case ElementType::int32:
    return "int32";
  case ElementType::int64:
    return "int64";
  }
  return "?";
}

// Fixed-length UTF-8 string type of exactly the text's size (HDF5 forbids size 0, so an empty
// string is one NUL byte; readers strip trailing NULs).
detail::Id string_type(std::size_t size, const std::string& file, const std::string& path) {
  detail::Id t = type_id(check(H5Tcopy(H5T_C_S1), file, path, "cannot make a string type"));
  check(H5Tset_size(t.get(), size == 0 ? 1 : size), file, path, "cannot size a string type");
  check(H5Tset_strpad(t.get(), H5T_STR_NULLPAD), file, path, "cannot make a string type");
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), file, path, "cannot make a string type");
  return t;
}

// Reads a string held by an attribute or a dataset, fixed- or variable-length.
template <class Read>
std::string read_text(hid_t stored_type, hid_t space, Read read, const std::string& file,
                      const std::string& path) {
  if (H5Tget_class(stored_type) != H5T_STRING) fail(file, path, "is not a string");
  if (H5Sget_simple_extent_npoints(space) != 1) fail(file, path, "is not a single string");
  // HDF5 converts no string between character sets: read in the one it was stored in (h5py
  // writes ASCII or UTF-8, this layer UTF-8).
  const H5T_cset_t cset = H5Tget_cset(stored_type);
  if (cset < 0) fail(file, path, "has no character set");
  if (H5Tis_variable_str(stored_type) > 0) {
    detail::Id t = type_id(check(H5Tcopy(H5T_C_S1), file, path, "cannot make a string type"));
    check(H5Tset_size(t.get(), H5T_VARIABLE), file, path, "cannot make a string type");
    check(H5Tset_cset(t.get(), cset), file, path, "cannot make a string type");
    char* p = nullptr;
    check(read(t.get(), &p), file, path, "cannot read the string");
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  const std::size_t size = H5Tget_size(stored_type);
  detail::Id t = string_type(size, file, path);
  check(H5Tset_cset(t.get(), cset), file, path, "cannot make a string type");
  std::string s(size, '\0');
  check(read(t.get(), s.data()), file, path, "cannot read the string");
  s.erase(s.find_last_not_of('\0') + 1);
  return s;
}

std::vector<hsize_t> to_hsize(const std::vector<std::size_t>& v) {
  return {v.begin(), v.end()};
}

} // namespace

namespace detail {
Id& Id::operator=(Id&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    closer_ = o.closer_;
    o.id_ = -1;
  }
  return *this;
}

void Id::reset() {
  if (id_ >= 0 && closer_) {
    Silence quiet;
    closer_(id_);
  }
  id_ = -1;
}
} // namespace detail

// ---- attributes ----

void Hdf5Object::set_attribute(const std::string& name, std::string_view value) {
  Silence quiet;
  const std::string where = path_ + " attribute " + name;
  if (H5Aexists(id(), name.c_str()) > 0) check(H5Adelete(id(), name.c_str()), file_, where, "cannot replace");
  detail::Id t = string_type(value.size(), file_, where);
  detail::Id space = space_id(check(H5Screate(H5S_SCALAR), file_, where, "cannot make a dataspace"));
  detail::Id a =
      attribute_id(check(H5Acreate2(id(), name.c_str(), t.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                         file_, where, "cannot create the attribute"));
  std::string buf(value);
  if (buf.empty()) buf.push_back('\0');
  check(H5Awrite(a.get(), t.get(), buf.data()), file_, where, "cannot write the attribute");
}

void Hdf5Object::set_attribute(const std::string& name, double value) {
  Silence quiet;
  const std::string where = path_ + " attribute " + name;
  if (H5Aexists(id(), name.c_str()) > 0) check(H5Adelete(id(), name.c_str()), file_, where, "cannot replace");
  detail::Id space = space_id(check(H5Screate(H5S_SCALAR), file_, where, "cannot make a dataspace"));
  detail::Id a = attribute_id(
      check(H5Acreate2(id(), name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), file_,
            where, "cannot create the attribute"));
  check(H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &value), file_, where, "cannot write the attribute");
}

void Hdf5Object::set_attribute(const std::string& name, std::span<const double> values) {
  Silence quiet;
  const std::string where = path_ + " attribute " + name;
  if (H5Aexists(id(), name.c_str()) > 0) check(H5Adelete(id(), name.c_str()), file_, where, "cannot replace");
  const hsize_t n = values.size();
  detail::Id space =
      space_id(check(H5Screate_simple(1, &n, nullptr), file_, where, "cannot make a dataspace"));
  detail::Id a = attribute_id(
      check(H5Acreate2(id(), name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), file_,
            where, "cannot create the attribute"));
  if (n > 0)
    check(H5Awrite(a.get(), H5T_NATIVE_DOUBLE, values.data()), file_, where, "cannot write the attribute");
}

bool Hdf5Object::has_attribute(const std::string& name) const {
  Silence quiet;
  const htri_t e = H5Aexists(id(), name.c_str());
  if (e < 0) fail(file_, path_ + " attribute " + name, "cannot query the attribute");
  return e > 0;
}

namespace {
detail::Id open_attribute(hid_t obj, const std::string& name, const std::string& file,
                          const std::string& where) {
  const htri_t e = H5Aexists(obj, name.c_str());
  if (e <= 0) fail(file, where, "no such attribute");
  return attribute_id(
      check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), file, where, "cannot open the attribute"));
}
} // namespace

std::string Hdf5Object::string_attribute(const std::string& name) const {
  Silence quiet;
  const std::string where = path_ + " attribute " + name;
  detail::Id a = open_attribute(id(), name, file_, where);
  detail::Id t = type_id(check(H5Aget_type(a.get()), file_, where, "cannot read the type"));
  detail::Id space = space_id(check(H5Aget_space(a.get()), file_, where, "cannot read the dataspace"));
  return read_text(
      t.get(), space.get(), [&](hid_t mem, void* buf) { return H5Aread(a.get(), mem, buf); }, file_, where);
}

std::vector<double> Hdf5Object::double_array_attribute(const std::string& name) const {
  Silence quiet;
  const std::string where = path_ + " attribute " + name;
  detail::Id a = open_attribute(id(), name, file_, where);
  detail::Id t = type_id(check(H5Aget_type(a.get()), file_, where, "cannot read the type"));
  if (H5Tget_class(t.get()) != H5T_FLOAT) fail(file_, where, "is not a floating-point attribute");
  detail::Id space = space_id(check(H5Aget_space(a.get()), file_, where, "cannot read the dataspace"));
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0) fail(file_, where, "cannot read the dataspace");
  std::vector<double> v(static_cast<std::size_t>(n));
  if (n > 0) check(H5Aread(a.get(), H5T_NATIVE_DOUBLE, v.data()), file_, where, "cannot read the attribute");
  return v;
}

double Hdf5Object::double_attribute(const std::string& name) const {
  const std::vector<double> v = double_array_attribute(name);
  if (v.size() != 1) throw Hdf5Error(file_, path_ + " attribute " + name, "is not a single number");
  return v[0];
}

namespace {
herr_t collect_attribute(hid_t, const char* name, const H5A_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}
} // namespace

std::vector<std::string> Hdf5Object::attribute_names() const {
  Silence quiet;
  std::vector<std::string> names;
  hsize_t idx = 0;
  check(H5Aiterate2(id(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attribute, &names), file_, path_,
        "cannot list the attributes");
  return names;
}

// ---- datasets ----

namespace {
std::vector<hsize_t> extent(hid_t ds, const std::string& file, const std::string& path) {
  detail::Id space = space_id(check(H5Dget_space(ds), file, path, "cannot read the dataspace"));
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail(file, path, "cannot read the dataspace");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}
} // namespace

bool Hdf5Dataset::is_string() const {
  Silence quiet;
  detail::Id t = type_id(check(H5Dget_type(id()), file_, path_, "cannot read the type"));
  return H5Tget_class(t.get()) == H5T_STRING;
}

ElementType Hdf5Dataset::element_type() const {
  Silence quiet;
  detail::Id t = type_id(check(H5Dget_type(id()), file_, path_, "cannot read the type"));
  const H5T_class_t c = H5Tget_class(t.get());
  const std::size_t size = H5Tget_size(t.get());
  if (c == H5T_FLOAT && size == 8) return ElementType::float64;
  if (c == H5T_INTEGER && size == 4 && H5Tget_sign(t.get()) == H5T_SGN_2) return ElementType::int32;
  if (c == H5T_INTEGER && size == 8 && H5Tget_sign(t.get()) == H5T_SGN_2) return ElementType::int64;
  throw Hdf5Error(file_, path_, "has an element type other than float64, int32 or int64");
}

std::vector<std::size_t> Hdf5Dataset::shape() const {
  Silence quiet;
  const std::vector<hsize_t> d = extent(id(), file_, path_);
  return {d.begin(), d.end()};
}

std::size_t Hdf5Dataset::rows() const {
  const auto s = shape();
  return s.empty() ? 1 : s[0];
}

std::size_t Hdf5Dataset::columns() const {
  const auto s = shape();
  return s.size() < 2 ? 1 : s[1];
}

template <Hdf5Element T> void Hdf5Dataset::append(std::span<const T> values) {
  Silence quiet;
  if (element_type() != element_of<T>())
    throw Hdf5Error(file_, path_,
                    std::string("cannot append ") + type_name(element_of<T>()) + " to a " +
                        type_name(element_type()) + " dataset");
  std::vector<hsize_t> dims = extent(id(), file_, path_);
  if (dims.empty() || dims.size() > 2) throw Hdf5Error(file_, path_, "is not a 1-D or 2-D dataset");
  const hsize_t cols = dims.size() == 2 ? dims[1] : 1;
  if (values.size() % cols != 0)
    throw Hdf5Error(file_, path_,
                    "cannot append " + std::to_string(values.size()) + " values to rows of " +
                        std::to_string(cols));
  if (values.empty()) return;
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = dims[0];
  count[0] = values.size() / cols;
  dims[0] += count[0];
  check(H5Dset_extent(id(), dims.data()), file_, path_, "cannot extend (is it appendable?)");
  detail::Id fspace = space_id(check(H5Dget_space(id()), file_, path_, "cannot read the dataspace"));
  check(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
        file_, path_, "cannot select the new rows");
  detail::Id mspace = space_id(check(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                                     file_, path_, "cannot make a dataspace"));
  check(H5Dwrite(id(), memory_type<T>(), mspace.get(), fspace.get(), H5P_DEFAULT, values.data()), file_,
        path_, "cannot write the new rows");
}

template <Hdf5Element T> void Hdf5Dataset::write(std::span<const T> values) {
  Silence quiet;
  if (element_type() != element_of<T>())
    throw Hdf5Error(file_, path_,
                    std::string("cannot write ") + type_name(element_of<T>()) + " to a " +
                        type_name(element_type()) + " dataset");
  hsize_t n = 1;
  for (hsize_t d : extent(id(), file_, path_)) n *= d;
  if (values.size() != n)
    throw Hdf5Error(file_, path_,
                    "holds " + std::to_string(n) + " values, not " + std::to_string(values.size()));
  if (n == 0) return;
  check(H5Dwrite(id(), memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), file_, path_,
        "cannot write the dataset");
}

template <Hdf5Element T> std::vector<T> Hdf5Dataset::read() const {
  Silence quiet;
  if (element_type() != element_of<T>())
    throw Hdf5Error(file_, path_,
                    std::string("holds ") + type_name(element_type()) + ", not " +
                        type_name(element_of<T>()));
  hsize_t n = 1;
  for (hsize_t d : extent(id(), file_, path_)) n *= d;
  std::vector<T> v(n);
  if (n > 0)
    check(H5Dread(id(), memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), file_, path_,
          "cannot read the dataset");
  return v;
}

std::string Hdf5Dataset::read_string() const {
  Silence quiet;
  detail::Id t = type_id(check(H5Dget_type(id()), file_, path_, "cannot read the type"));
  detail::Id space = space_id(check(H5Dget_space(id()), file_, path_, "cannot read the dataspace"));
  return read_text(
      t.get(), space.get(),
      [&](hid_t mem, void* buf) {
        const herr_t rc = H5Dread(id(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
        return rc;
      },
      file_, path_);
}

template void Hdf5Dataset::append<double>(std::span<const double>);
template void Hdf5Dataset::append<std::int32_t>(std::span<const std::int32_t>);
template void Hdf5Dataset::append<std::int64_t>(std::span<const std::int64_t>);
template void Hdf5Dataset::write<double>(std::span<const double>);
template void Hdf5Dataset::write<std::int32_t>(std::span<const std::int32_t>);
template void Hdf5Dataset::write<std::int64_t>(std::span<const std::int64_t>);
template std::vector<double> Hdf5Dataset::read<double>() const;
template std::vector<std::int32_t> Hdf5Dataset::read<std::int32_t>() const;
template std::vector<std::int64_t> Hdf5Dataset::read<std::int64_t>() const;

// ---- groups ----

std::string Hdf5Group::child_path(const std::string& name) const {
  return path_ == "/" ? "/" + name : path_ + "/" + name;
}

namespace {
// Link creation plist that makes missing parent groups.
detail::Id intermediate_lcpl(const std::string& file, const std::string& path) {
  detail::Id p = plist_id(check(H5Pcreate(H5P_LINK_CREATE), file, path, "cannot make a property list"));
  check(H5Pset_create_intermediate_group(p.get(), 1), file, path, "cannot set a property");
  return p;
}

void check_name(const std::string& name, const std::string& file, const std::string& path) {
  if (name.empty() || name.front() == '/')
    throw Hdf5Error(file, path, "'" + name + "' is not a relative object name");
}
} // namespace

Hdf5Group Hdf5Group::create_group(const std::string& name) {
  Silence quiet;
  const std::string p = child_path(name);
  check_name(name, file_, p);
  detail::Id lcpl = intermediate_lcpl(file_, p);
  detail::Id gcpl = plist_id(check(H5Pcreate(H5P_GROUP_CREATE), file_, p, "cannot make a property list"));
  check(H5Pset_link_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), file_, p,
        "cannot set a property");
  const hid_t g = H5Gcreate2(id(), name.c_str(), lcpl.get(), gcpl.get(), H5P_DEFAULT);
  return Hdf5Group(detail::Id(check(g, file_, p, "cannot create the group"), H5Gclose), file_, p);
}

bool Hdf5Group::contains(const std::string& name) const {
  Silence quiet;
  if (name.empty()) return false;
  // H5Lexists fails rather than answering when a parent is missing: test each prefix.
  for (std::size_t pos = name.find('/');; pos = name.find('/', pos + 1)) {
    const std::string prefix = name.substr(0, pos);
    const htri_t e = H5Lexists(id(), prefix.c_str(), H5P_DEFAULT);
    if (e < 0) fail(file_, child_path(prefix), "cannot look up the object");
    if (e == 0) return false;
    if (pos == std::string::npos) return true;
  }
}

Hdf5Group Hdf5Group::open_group(const std::string& name) const {
  const std::string p = child_path(name);
  check_name(name, file_, p);
  if (!contains(name)) throw Hdf5Error(file_, p, "no such group");
  Silence quiet;
  const hid_t g = H5Gopen2(id(), name.c_str(), H5P_DEFAULT);
  return Hdf5Group(detail::Id(check(g, file_, p, "cannot open as a group"), H5Gclose), file_, p);
}

namespace {
herr_t collect_link(hid_t, const char* name, const H5L_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}
} // namespace

std::vector<std::string> Hdf5Group::children() const {
  Silence quiet;
  std::vector<std::string> names;
  hsize_t idx = 0;
  unsigned flags = 0;
  {
    detail::Id gcpl = plist_id(check(H5Gget_create_plist(id()), file_, path_, "cannot read the group"));
    H5Pget_link_creation_order(gcpl.get(), &flags);
  }
  const H5_index_t order = (flags & H5P_CRT_ORDER_INDEXED) ? H5_INDEX_CRT_ORDER : H5_INDEX_NAME;
  check(H5Literate(id(), order, H5_ITER_INC, &idx, collect_link, &names), file_, path_,
        "cannot list the members");
  return names;
}

Hdf5Dataset Hdf5Group::create_dataset(const std::string& name, ElementType type,
                                      const std::vector<std::size_t>& shape) {
  Silence quiet;
  const std::string p = child_path(name);
  check_name(name, file_, p);
  const std::vector<hsize_t> dims = to_hsize(shape);
  detail::Id space = space_id(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                                    file_, p, "cannot make a dataspace"));
  detail::Id lcpl = intermediate_lcpl(file_, p);
  const hid_t d =
      H5Dcreate2(id(), name.c_str(), file_type(type), space.get(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT);
  return Hdf5Dataset(detail::Id(check(d, file_, p, "cannot create the dataset"), H5Dclose), file_, p);
}

Hdf5Dataset Hdf5Group::create_appendable(const std::string& name, ElementType type, std::size_t columns,
                                         std::size_t chunk_rows) {
  Silence quiet;
  const std::string p = child_path(name);
  check_name(name, file_, p);
  if (chunk_rows == 0) throw Hdf5Error(file_, p, "chunk_rows must be positive");
  std::vector<hsize_t> dims{0}, max{H5S_UNLIMITED}, chunk{chunk_rows};
  if (columns > 0) {
    dims.push_back(columns);
    max.push_back(columns);
    chunk.push_back(columns);
  }
  detail::Id space = space_id(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max.data()),
                                    file_, p, "cannot make a dataspace"));
  detail::Id dcpl = plist_id(check(H5Pcreate(H5P_DATASET_CREATE), file_, p, "cannot make a property list"));
  check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), file_, p,
        "cannot set chunks");
  detail::Id lcpl = intermediate_lcpl(file_, p);
  const hid_t d =
      H5Dcreate2(id(), name.c_str(), file_type(type), space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT);
  return Hdf5Dataset(detail::Id(check(d, file_, p, "cannot create the dataset"), H5Dclose), file_, p);
}

template <Hdf5Element T>
Hdf5Dataset Hdf5Group::write_dataset(const std::string& name, std::span<const T> values,
                                     std::size_t columns) {
  std::vector<std::size_t> shape{values.size()};
  if (columns > 0) {
    if (values.size() % columns != 0)
      throw Hdf5Error(file_, child_path(name),
                      std::to_string(values.size()) + " values do not fill rows of " +
                          std::to_string(columns));
    shape = {values.size() / columns, columns};
  }
  Hdf5Dataset d = create_dataset(name, element_of<T>(), shape);
  d.write(values);
  return d;
}

template Hdf5Dataset Hdf5Group::write_dataset<double>(const std::string&, std::span<const double>,
                                                      std::size_t);
template Hdf5Dataset Hdf5Group::write_dataset<std::int32_t>(const std::string&, std::span<const std::int32_t>,
                                                            std::size_t);
template Hdf5Dataset Hdf5Group::write_dataset<std::int64_t>(const std::string&, std::span<const std::int64_t>,
                                                            std::size_t);

Hdf5Dataset Hdf5Group::write_float32_compressed(const std::string& name, std::span<const double> values,
                                                std::size_t columns) {
  Silence quiet;
  const std::string p = child_path(name);
  check_name(name, file_, p);
  if (columns > 0 && values.size() % columns != 0)
    throw Hdf5Error(file_, p,
                    std::to_string(values.size()) + " values do not fill rows of " + std::to_string(columns));
  const hsize_t n = values.size();
  std::vector<hsize_t> dims{n}, chunk{std::max<hsize_t>(1, std::min<hsize_t>(n, 16384))};
  if (columns > 0) {
    dims = {n / columns, columns};
    chunk = {std::max<hsize_t>(1, std::min<hsize_t>(n / columns, 4096)), columns};
  }
  detail::Id space = space_id(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                                    file_, p, "cannot make a dataspace"));
  detail::Id dcpl = plist_id(check(H5Pcreate(H5P_DATASET_CREATE), file_, p, "cannot make a property list"));
  check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), file_, p,
        "cannot set chunks");
  check(H5Pset_shuffle(dcpl.get()), file_, p, "cannot set the shuffle filter");
  check(H5Pset_deflate(dcpl.get(), 6), file_, p, "cannot set deflate compression");
  detail::Id lcpl = intermediate_lcpl(file_, p);
  const hid_t d =
      H5Dcreate2(id(), name.c_str(), H5T_IEEE_F32LE, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT);
  Hdf5Dataset out(detail::Id(check(d, file_, p, "cannot create the dataset"), H5Dclose), file_, p);
  // HDF5 converts the doubles to float32 (round to nearest) as it writes.
  if (n > 0)
    check(H5Dwrite(out.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), file_, p,
          "cannot write the dataset");
  return out;
}

Hdf5Dataset Hdf5Group::write_string(const std::string& name, std::string_view value) {
  Silence quiet;
  const std::string p = child_path(name);
  check_name(name, file_, p);
  detail::Id t = string_type(value.size(), file_, p);
  detail::Id space = space_id(check(H5Screate(H5S_SCALAR), file_, p, "cannot make a dataspace"));
  detail::Id lcpl = intermediate_lcpl(file_, p);
  const hid_t d = H5Dcreate2(id(), name.c_str(), t.get(), space.get(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT);
  Hdf5Dataset ds(detail::Id(check(d, file_, p, "cannot create the dataset"), H5Dclose), file_, p);
  std::string buf(value);
  if (buf.empty()) buf.push_back('\0');
  check(H5Dwrite(ds.id(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), file_, p,
        "cannot write the dataset");
  return ds;
}

Hdf5Dataset Hdf5Group::open_dataset(const std::string& name) const {
  const std::string p = child_path(name);
  check_name(name, file_, p);
  if (!contains(name)) throw Hdf5Error(file_, p, "no such dataset");
  Silence quiet;
  const hid_t d = H5Dopen2(id(), name.c_str(), H5P_DEFAULT);
  return Hdf5Dataset(detail::Id(check(d, file_, p, "cannot open as a dataset"), H5Dclose), file_, p);
}

// ---- files ----

namespace {
// Format 1.8 or later: needed for link creation order and compact groups; every HDF5 reader
// of the last decade (h5py, ParaView, HDFView) reads it.
detail::Id file_access(const std::string& file, bool locking = true) {
  detail::Id fapl = plist_id(check(H5Pcreate(H5P_FILE_ACCESS), file, "", "cannot make a property list"));
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST), file, "",
        "cannot set a property");
  if (!locking) check(H5Pset_file_locking(fapl.get(), false, true), file, "", "cannot turn file locking off");
  return fapl;
}
// HDF5 refuses to open a second file of a name it has open (the file on disk, read by someone
// else in this process, or another image of it): an in-memory file gets a name of its own,
// unique by thread and clock (one thread cannot make two in the same nanosecond).
std::string memory_name(const std::string& name) {
  std::ostringstream s;
  s << name << " (in memory, thread " << std::this_thread::get_id() << ", "
    << std::chrono::steady_clock::now().time_since_epoch().count() << ")";
  return s.str();
}
} // namespace

Hdf5File Hdf5File::create(const std::string& path, bool overwrite) {
  Silence quiet;
  detail::Id fapl = file_access(path);
  detail::Id fcpl = plist_id(check(H5Pcreate(H5P_FILE_CREATE), path, "", "cannot make a property list"));
  check(H5Pset_link_creation_order(fcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), path, "",
        "cannot set a property");
  const hid_t f = H5Fcreate(path.c_str(), overwrite ? H5F_ACC_TRUNC : H5F_ACC_EXCL, fcpl.get(), fapl.get());
  return Hdf5File(detail::Id(check(f, path, "", "cannot create the file"), H5Fclose), path);
}

Hdf5File Hdf5File::open(const std::string& path, bool writable, Locking locking) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Hdf5Error(path, "", "no such file");
  Silence quiet;
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw Hdf5Error(path, "", "is not an HDF5 file");
  }
  detail::Id fapl = file_access(path, locking == Locking::on);
  const hid_t f = H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl.get());
  return Hdf5File(detail::Id(check(f, path, "", "cannot open the file"), H5Fclose), path);
}

Hdf5File Hdf5File::create_in_memory(const std::string& name) {
  Silence quiet;
  detail::Id fapl = file_access(name);
  // The lowest format bound gives a version 0 superblock: HDF5 1.10's H5Fget_file_image leaves
  // the checksum of a version 2 superblock stale in the image of an open file (readers then
  // refuse it). The objects inside keep the 1.8 features this layer uses (creation order).
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_EARLIEST, H5F_LIBVER_LATEST), name, "",
        "cannot set a property");
  // Grows by 1 MiB steps; backing_store false: H5Fclose writes nothing anywhere.
  check(H5Pset_fapl_core(fapl.get(), std::size_t{1} << 20, false), name, "",
        "cannot set the in-memory driver");
  detail::Id fcpl = plist_id(check(H5Pcreate(H5P_FILE_CREATE), name, "", "cannot make a property list"));
  check(H5Pset_link_creation_order(fcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), name, "",
        "cannot set a property");
  const hid_t f = H5Fcreate(memory_name(name).c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get());
  return Hdf5File(detail::Id(check(f, name, "", "cannot create the file in memory"), H5Fclose), name);
}

Hdf5File Hdf5File::open_image(const std::string& name, std::string_view bytes) {
  Silence quiet;
  // Without the signature at 0 or after a user block, it is not worth handing to HDF5.
  static constexpr std::string_view signature("\x89HDF\r\n\x1a\n", 8);
  bool found = false;
  for (std::size_t at = 0; at + 8 <= bytes.size() && at <= 4096 && !found; at = at ? 2 * at : 512)
    found = bytes.substr(at, 8) == signature;
  if (!found) throw Hdf5Error(name, "", "is not an HDF5 file");
  detail::Id fapl = file_access(name);
  check(H5Pset_fapl_core(fapl.get(), bytes.size(), false), name, "", "cannot set the in-memory driver");
  // HDF5 copies the image (no callbacks set), so `bytes` need not outlive the file.
  check(H5Pset_file_image(fapl.get(), const_cast<char*>(bytes.data()), bytes.size()), name, "",
        "cannot hand the image to HDF5");
  const hid_t f = H5Fopen(memory_name(name).c_str(), H5F_ACC_RDONLY, fapl.get());
  return Hdf5File(detail::Id(check(f, name, "", "cannot open the file"), H5Fclose), name);
}

std::string Hdf5File::image() {
  flush();
  Silence quiet;
  const ssize_t n = H5Fget_file_image(id_.get(), nullptr, 0);
  if (n < 0) fail(path_, "", "cannot get the file image");
  std::string out(static_cast<std::size_t>(n), '\0');
  if (H5Fget_file_image(id_.get(), out.data(), out.size()) != n) fail(path_, "", "cannot get the file image");
  return out;
}

Hdf5Group Hdf5File::root() const {
  Silence quiet;
  if (!id_.valid()) throw Hdf5Error(path_, "/", "the file is closed");
  const hid_t g = H5Gopen2(id_.get(), "/", H5P_DEFAULT);
  return Hdf5Group(detail::Id(check(g, path_, "/", "cannot open the root group"), H5Gclose), path_, "/");
}

void Hdf5File::flush() {
  Silence quiet;
  if (!id_.valid()) throw Hdf5Error(path_, "", "the file is closed");
  check(H5Fflush(id_.get(), H5F_SCOPE_GLOBAL), path_, "", "cannot flush the file");
}

void Hdf5File::close() {
  if (!id_.valid()) return;
  Silence quiet;
  // The identifier is given up even when closing fails: never close it twice.
  const herr_t rc = H5Fclose(id_.release());
  check(rc, path_, "", "cannot close the file");
}

} // namespace dem::io
