// Thin RAII and error layer over HDF5's C API: every failure becomes a DataError naming the file
// and the key, with the innermost message from HDF5's error stack.
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "tess/data/dataset.hpp"

namespace tess::data {

// Debian's libhdf5 is built without thread safety: every public entry point holds this lock,
// and turns off HDF5's automatic error printing (errors are reported as exceptions instead).
class Hdf5Lock {
 public:
  Hdf5Lock();

 private:
  std::lock_guard<std::recursive_mutex> guard_;
};

// "file: key: what" (the key is left out when empty).
[[noreturn]] void fail(const std::string& file, const std::string& key, const std::string& what);

// The most specific message on HDF5's current error stack ("" when the stack is empty).
std::string hdf5_message();

// Throws DataError("file: key: what: <HDF5's message>") when `status` is negative.
hid_t check(hid_t status, const std::string& file, const std::string& key, const std::string& what);

// An owned HDF5 identifier of any kind, closed with H5Idec_ref.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  Handle(hid_t id, const std::string& file, const std::string& key, const std::string& what)
      : id_(check(id, file, key, what)) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset();

 private:
  hid_t id_ = -1;
};

// Element types of the layout, with their numpy names for messages.
enum class Dtype { float32, float64, int64, uint8 };
const char* dtype_name(Dtype t);
hid_t native_type(Dtype t);
// numpy-style name of a stored type ("float64", "uint8", "string", ...).
std::string describe_type(hid_t type);
bool type_is(hid_t type, Dtype t);

// Where the thing is, for messages: the file and the group key ("data/demo_3").
struct Where {
  std::string file;
  std::string key;
  std::string at(const std::string& child) const { return key.empty() ? child : key + "/" + child; }
};

// Opens an existing HDF5 file read-only, saying whether a failure looks like truncation. All
// readers share these access properties: HDF5 refuses a second open with different ones.
Handle open_read_only(const std::string& path);

// Whether group/name exists; a damaged group that cannot answer is a DataError on w.at(name).
bool has_link(hid_t group, const std::string& name, const Where& w);
std::vector<std::string> child_names(hid_t group, const Where& where);
std::vector<std::string> attribute_names(hid_t object, const Where& where);
std::string dims_text(const std::vector<hsize_t>& dims);  // "(120, 7)"

// Attributes: strings are variable-length UTF-8 as h5py writes a Python str.
void write_string(hid_t object, const std::string& name, const std::string& value, const Where& w);
void write_strings(hid_t object, const std::string& name, const std::vector<std::string>& values,
                   const Where& w);
void write_int(hid_t object, const std::string& name, std::int64_t value, const Where& w);
void write_uint(hid_t object, const std::string& name, std::uint64_t value, const Where& w);
std::string read_string(hid_t object, const std::string& name, const Where& w);
std::vector<std::string> read_strings(hid_t object, const std::string& name, const Where& w);
std::int64_t read_int(hid_t object, const std::string& name, const Where& w);
std::uint64_t read_uint(hid_t object, const std::string& name, const Where& w);

// A fixed-length byte-string dataset, as numpy's dtype 'S' arrays (robomimic's masks).
void write_byte_strings(hid_t group, const std::string& name,
                        const std::vector<std::string>& values, const Where& w);
std::vector<std::string> read_byte_strings(hid_t group, const std::string& name, const Where& w);

// A chunked, Fletcher32-checksummed dataset; gzip_level > 0 adds deflate before the checksum.
void write_array(hid_t group, const std::string& name, Dtype t, const std::vector<hsize_t>& dims,
                 const void* data, const std::vector<hsize_t>& chunk, int gzip_level,
                 const Where& w);
// Stored type and shape of a dataset (which must exist).
struct ArrayShape {
  Handle type;
  std::vector<hsize_t> dims;
};
ArrayShape array_shape(hid_t group, const std::string& name, const Where& w);
// Reads the whole dataset into `out` (sized by the caller) as type `t`.
void read_array(hid_t group, const std::string& name, Dtype t, void* out, const Where& w);

}  // namespace tess::data
