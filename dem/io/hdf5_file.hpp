#pragma once
// A thin RAII layer over the HDF5 C API, covering what the simulation records need: files,
// groups, fixed and extendible (appendable by rows) 1-D and 2-D datasets of double, int32 and
// int64, scalar string datasets, and string and double attributes.
//
// Every HDF5 failure becomes an Hdf5Error naming the file and the object path. HDF5's own
// automatic error printing is switched off only for the duration of each call (and restored
// after), so the layer keeps no global state and leaves a caller's HDF5 settings alone.
//
// Objects hold HDF5 identifiers and close them on destruction. A file stays open until its
// Hdf5File and every Hdf5Group / Hdf5Dataset opened from it are gone (HDF5's "weak" close), so
// no handle can dangle. The serial HDF5 library is not thread-safe: use one thread per process.
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace dem::io {

class Hdf5Error : public std::runtime_error {
public:
  Hdf5Error(const std::string& file, const std::string& object, const std::string& what);
  const std::string& file() const { return file_; }
  const std::string& object() const { return object_; }

private:
  std::string file_, object_;
};

/// Tells HDF5 not to close what is still open when the process exits. Call first thing in
/// main(), before any other HDF5 call. Every file of this layer is closed by its owner before
/// exit; what can be left is a file whose close failed (a full disk), and HDF5 1.10's exit
/// handler crashes on exactly that file (H5F__close_cb). Without the handler, the kernel closes
/// its descriptor and the error already reported stands.
void hdf5_no_cleanup_at_exit();

/// Whether the HDF5 library serialises calls from several threads (Debian's build does): files
/// may then be written from concurrent simulations, one file per thread.
bool hdf5_is_thread_safe();

/// Element types of numeric datasets (stored little-endian).
enum class ElementType { float64, int32, int64 };

/// The C++ types that may be stored: double, std::int32_t, std::int64_t.
template <class T>
concept Hdf5Element =
    std::same_as<T, double> || std::same_as<T, std::int32_t> || std::same_as<T, std::int64_t>;

namespace detail {
// Owns one HDF5 identifier (hid_t is int64_t in HDF5 >= 1.10; checked in the .cpp).
class Id {
public:
  using Closer = int (*)(std::int64_t);
  Id() = default;
  Id(std::int64_t id, Closer closer) : id_(id), closer_(closer) {}
  Id(Id&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
  Id& operator=(Id&& o) noexcept;
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  ~Id() { reset(); }
  std::int64_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset();
  /// Gives up ownership without closing (after the caller closed it).
  std::int64_t release() {
    const std::int64_t id = id_;
    id_ = -1;
    return id;
  }

private:
  std::int64_t id_ = -1;
  Closer closer_ = nullptr;
};
} // namespace detail

/// A group or a dataset: something that carries attributes.
class Hdf5Object {
public:
  const std::string& file_name() const { return file_; }
  const std::string& path() const { return path_; } // absolute, e.g. "/timeseries/time"

  /// Creates or replaces an attribute.
  void set_attribute(const std::string& name, std::string_view value);
  void set_attribute(const std::string& name, const char* value) {
    set_attribute(name, std::string_view(value));
  }
  void set_attribute(const std::string& name, double value);
  void set_attribute(const std::string& name, std::span<const double> values); // 1-D array
  bool has_attribute(const std::string& name) const;
  std::string string_attribute(const std::string& name) const;
  double double_attribute(const std::string& name) const; // a scalar or a 1-element array
  std::vector<double> double_array_attribute(const std::string& name) const;
  std::vector<std::string> attribute_names() const;

protected:
  Hdf5Object(detail::Id id, std::string file, std::string path)
      : id_(std::move(id)), file_(std::move(file)), path_(std::move(path)) {}
  std::int64_t id() const { return id_.get(); }

  detail::Id id_;
  std::string file_, path_;
};

class Hdf5Dataset : public Hdf5Object {
public:
  ElementType element_type() const; // throws for string datasets
  bool is_string() const;
  std::vector<std::size_t> shape() const; // current extent; empty for a scalar
  std::size_t rows() const;               // first extent (1 for a scalar)
  std::size_t columns() const;            // second extent, 1 for a 1-D dataset

  /// Appends whole rows (row-major; size a multiple of columns()) to an extendible dataset.
  template <Hdf5Element T> void append(std::span<const T> values);
  /// Writes the whole dataset; the size must equal the product of the extents.
  template <Hdf5Element T> void write(std::span<const T> values);
  /// Reads the whole dataset row-major; T must match element_type() (no silent conversion).
  template <Hdf5Element T> std::vector<T> read() const;
  std::string read_string() const; // a scalar string dataset

private:
  friend class Hdf5Group;
  using Hdf5Object::Hdf5Object;
};

class Hdf5Group : public Hdf5Object {
public:
  /// Creates a group; `name` is relative and may contain '/' (missing parents are created).
  /// Groups track creation order, so children() lists them in the order they were made.
  Hdf5Group create_group(const std::string& name);
  Hdf5Group open_group(const std::string& name) const;
  /// Whether a link `name` (relative, may contain '/') exists.
  bool contains(const std::string& name) const;
  /// Names of the direct members, in creation order where tracked, else by name.
  std::vector<std::string> children() const;

  /// Fixed dataset of the given extents (1-D: {n}; 2-D: {n, m}; extents may be 0).
  Hdf5Dataset create_dataset(const std::string& name, ElementType type,
                             const std::vector<std::size_t>& shape);
  /// Extendible dataset with 0 rows: 1-D if columns == 0, else rows x columns. Chunked by
  /// `chunk_rows` rows: appends touch whole chunks, so a chunk holds many samples.
  Hdf5Dataset create_appendable(const std::string& name, ElementType type, std::size_t columns = 0,
                                std::size_t chunk_rows = 1024);
  /// Creates and writes a fixed dataset: 1-D if columns == 0, else (size / columns) x columns.
  template <Hdf5Element T>
  Hdf5Dataset write_dataset(const std::string& name, std::span<const T> values, std::size_t columns = 0);
  /// Creates and writes a dataset of the values rounded to float32 (1-D if columns == 0, else
  /// rows x columns), chunked and compressed (shuffle + deflate): for curves that figures read
  /// and nothing computes on, at a quarter or less of their float64 size. Read it with h5py; C++
  /// readers of this layer see float64 only.
  Hdf5Dataset write_float32_compressed(const std::string& name, std::span<const double> values,
                                       std::size_t columns = 0);
  /// Scalar string dataset (UTF-8), for text too large for an attribute (e.g. a JSON config).
  Hdf5Dataset write_string(const std::string& name, std::string_view value);
  Hdf5Dataset open_dataset(const std::string& name) const;

private:
  friend class Hdf5File;
  using Hdf5Object::Hdf5Object;
  std::string child_path(const std::string& name) const;
};

class Hdf5File {
public:
  /// Creates a file; an existing one is replaced if `overwrite`, else it is an error.
  static Hdf5File create(const std::string& path, bool overwrite = true);
  /// Whether HDF5 locks the file (flock) while it is open: with a lock, opening a file to write
  /// fails while another process reads it, and the other way round.
  enum class Locking { on, off };
  /// Opens an existing HDF5 file; a missing or non-HDF5 file is an Hdf5Error.
  static Hdf5File open(const std::string& path, bool writable = false, Locking locking = Locking::on);
  /// A file built in memory only (HDF5's core driver without a backing store): nothing touches
  /// the disk until the caller writes image() out (durable_file.hpp), so a full disk or a kill
  /// can never leave a half-written HDF5 file or HDF5 library state behind. `name` labels errors.
  static Hdf5File create_in_memory(const std::string& name);
  /// Opens the bytes of an HDF5 file (as read_file returns them) read-only, in memory: a damaged
  /// image is an Hdf5Error, and I/O errors were the reader's, before HDF5 saw anything.
  static Hdf5File open_image(const std::string& name, std::string_view bytes);
  /// The bytes of the whole file (after a flush): for a file made by create_in_memory.
  std::string image();

  Hdf5Group root() const;
  Hdf5Group group(const std::string& path) const { return root().open_group(path); }
  Hdf5Dataset dataset(const std::string& path) const { return root().open_dataset(path); }
  /// Writes HDF5's buffers to disk: after this the file on disk is complete and readable.
  void flush();
  /// Closes this handle, reporting any error (the destructor cannot).
  void close();
  const std::string& path() const { return path_; }

private:
  Hdf5File(detail::Id id, std::string path) : id_(std::move(id)), path_(std::move(path)) {}
  detail::Id id_;
  std::string path_;
};

} // namespace dem::io
