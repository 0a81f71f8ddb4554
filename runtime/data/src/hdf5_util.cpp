// HDF5 C API helpers: error capture into DataError, owned handles, typed attributes and arrays.
#include "hdf5_util.hpp"

#include <cstdio>
#include <cstring>
#include <sstream>

namespace tess::data {

namespace {

std::recursive_mutex& library_mutex() {
  static std::recursive_mutex m;
  return m;
}

// A layout element type's numpy name, in-memory type and little-endian stored type.
struct TypeInfo {
  const char* name;
  hid_t native, stored;
};

TypeInfo type_info(Dtype t) {
  switch (t) {
    case Dtype::float32:
      return {"float32", H5T_NATIVE_FLOAT, H5T_IEEE_F32LE};
    case Dtype::float64:
      return {"float64", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE};
    case Dtype::int64:
      return {"int64", H5T_NATIVE_INT64, H5T_STD_I64LE};
    case Dtype::uint8:
      return {"uint8", H5T_NATIVE_UINT8, H5T_STD_U8LE};
  }
  return {"?", -1, -1};
}

// A variable-length UTF-8 string type, h5py's type for a Python str.
Handle vlen_string_type() {
  Handle t(H5Tcopy(H5T_C_S1));
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return t;
}

herr_t collect_error(unsigned, const H5E_error2_t* e, void* out) {
  auto* messages = static_cast<std::vector<std::string>*>(out);
  if (e->desc && *e->desc) messages->emplace_back(e->desc);
  return 0;
}

herr_t collect_link(hid_t, const char* name, const H5L_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}

herr_t collect_attribute(hid_t, const char* name, const H5A_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}

// Attribute `name` of `object`, opened, with its type's class checked.
Handle open_attribute(hid_t object, const std::string& name, H5T_class_t want, const char* what,
                      const Where& w) {
  const std::string what_failed = "cannot read attribute '" + name + "'";
  if (check(H5Aexists(object, name.c_str()), w.file, w.key, what_failed) == 0)
    fail(w.file, w.key, "missing attribute '" + name + "'");
  Handle a(H5Aopen(object, name.c_str(), H5P_DEFAULT), w.file, w.key,
           "cannot open attribute '" + name + "'");
  Handle type(H5Aget_type(a), w.file, w.key, "cannot read attribute '" + name + "'");
  if (H5Tget_class(type) != want)
    fail(w.file, w.key,
         "attribute '" + name + "': expected " + what + ", found " + describe_type(type));
  return a;
}

hssize_t element_count(hid_t attribute, const std::string& name, const Where& w) {
  Handle space(H5Aget_space(attribute), w.file, w.key, "cannot read attribute '" + name + "'");
  return H5Sget_simple_extent_npoints(space);
}

// Strings of a string-typed attribute or dataset, fixed or variable length.
std::vector<std::string> read_string_values(hid_t object, bool is_attribute,
                                            const std::string& name, const Where& w) {
  const std::string what = "cannot read '" + name + "'";
  Handle type(is_attribute ? H5Aget_type(object) : H5Dget_type(object), w.file, w.key, what);
  Handle space(is_attribute ? H5Aget_space(object) : H5Dget_space(object), w.file, w.key, what);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<std::string> out;
  if (n <= 0) return out;
  if (H5Tis_variable_str(type) > 0) {
    Handle mem = vlen_string_type();
    std::vector<char*> raw(n, nullptr);
    herr_t s = is_attribute ? H5Aread(object, mem, raw.data())
                            : H5Dread(object, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
    check(s, w.file, w.key, what);
    for (char* p : raw) out.emplace_back(p ? p : "");
    H5Dvlen_reclaim(mem, space, H5P_DEFAULT, raw.data());
    return out;
  }
  const size_t size = H5Tget_size(type);
  Handle mem(H5Tcopy(H5T_C_S1));
  H5Tset_size(mem, size);
  H5Tset_strpad(mem, H5T_STR_NULLPAD);
  std::vector<char> raw(size * n, '\0');
  herr_t s = is_attribute ? H5Aread(object, mem, raw.data())
                          : H5Dread(object, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
  check(s, w.file, w.key, what);
  for (hssize_t i = 0; i < n; ++i) {
    const char* p = raw.data() + i * size;
    out.emplace_back(p, strnlen(p, size));
  }
  return out;
}

}  // namespace

Hdf5Lock::Hdf5Lock() : guard_(library_mutex()) { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

void fail(const std::string& file, const std::string& key, const std::string& what) {
  throw DataError(file + ": " + (key.empty() ? "" : key + ": ") + what);
}

std::string hdf5_message() {
  std::vector<std::string> messages;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &messages);
  H5Eclear2(H5E_DEFAULT);
  return messages.empty() ? std::string() : messages.back();
}

hid_t check(hid_t status, const std::string& file, const std::string& key,
            const std::string& what) {
  if (status >= 0) return status;
  std::string detail = hdf5_message();
  fail(file, key, detail.empty() ? what : what + " (" + detail + ")");
}

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    o.id_ = -1;
  }
  return *this;
}

void Handle::reset() {
  if (id_ >= 0 && H5Iis_valid(id_) > 0) H5Idec_ref(id_);
  id_ = -1;
}

const char* dtype_name(Dtype t) { return type_info(t).name; }

hid_t native_type(Dtype t) { return type_info(t).native; }

std::string describe_type(hid_t type) {
  const size_t bits = H5Tget_size(type) * 8;
  switch (H5Tget_class(type)) {
    case H5T_INTEGER:
      return (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(bits);
    case H5T_FLOAT:
      return "float" + std::to_string(bits);
    case H5T_STRING:
      return "string";
    case H5T_COMPOUND:
      return "compound";
    case H5T_ENUM:
      return "enum";
    default:
      return "an unsupported type";
  }
}

bool type_is(hid_t type, Dtype t) {
  const H5T_class_t c = H5Tget_class(type);
  const size_t size = H5Tget_size(type);
  switch (t) {
    case Dtype::float32:
      return c == H5T_FLOAT && size == 4;
    case Dtype::float64:
      return c == H5T_FLOAT && size == 8;
    case Dtype::int64:
      return c == H5T_INTEGER && size == 8 && H5Tget_sign(type) == H5T_SGN_2;
    case Dtype::uint8:
      return c == H5T_INTEGER && size == 1 && H5Tget_sign(type) == H5T_SGN_NONE;
  }
  return false;
}

Handle open_read_only(const std::string& path) {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl);
  if (file >= 0) return Handle(file);
  // Read the stack before any other HDF5 call (closing fapl included) clears it.
  const std::string detail = hdf5_message();
  unsigned long long eof = 0, stored = 0;
  if (std::sscanf(detail.c_str(),
                  "truncated file: eof = %llu, sblock->base_addr = %*u, stored_eof = %llu", &eof,
                  &stored) == 2)
    fail(path, "",
         "the file is truncated: " + std::to_string(eof) + " of " + std::to_string(stored) +
             " bytes (an interrupted write or copy)");
  if (detail.find("truncated") != std::string::npos)
    fail(path, "", "the file is truncated (" + detail + ")");
  fail(path, "",
       "cannot open as HDF5 (" + (detail.empty() ? std::string("unknown error") : detail) + ")");
}

bool has_link(hid_t group, const std::string& name, const Where& w) {
  // H5Lexists fails rather than answering when an intermediate group is missing, so each
  // prefix is asked in turn and a failure means damage.
  size_t start = 0;
  while (true) {
    size_t slash = name.find('/', start);
    std::string prefix = name.substr(0, slash);
    if (check(H5Lexists(group, prefix.c_str(), H5P_DEFAULT), w.file, w.at(name), "cannot read") ==
        0)
      return false;
    if (slash == std::string::npos) return true;
    start = slash + 1;
  }
}

std::vector<std::string> child_names(hid_t group, const Where& w) {
  std::vector<std::string> names;
  check(H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_link, &names), w.file, w.key,
        "cannot list the group");
  return names;
}

std::vector<std::string> attribute_names(hid_t object, const Where& w) {
  std::vector<std::string> names;
  check(H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_attribute, &names), w.file,
        w.key, "cannot list attributes");
  return names;
}

std::string dims_text(const std::vector<hsize_t>& dims) {
  std::ostringstream s;
  s << '(';
  for (size_t i = 0; i < dims.size(); ++i) s << (i ? ", " : "") << dims[i];
  if (dims.size() == 1) s << ',';
  s << ')';
  return s.str();
}

void write_string(hid_t object, const std::string& name, const std::string& value, const Where& w) {
  Handle type = vlen_string_type();
  Handle space(H5Screate(H5S_SCALAR));
  const std::string what = "cannot write attribute '" + name + "'";
  Handle a(H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), w.file, w.key,
           what);
  const char* p = value.c_str();
  check(H5Awrite(a, type, &p), w.file, w.key, what);
}

void write_strings(hid_t object, const std::string& name, const std::vector<std::string>& values,
                   const Where& w) {
  Handle type = vlen_string_type();
  hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr));
  const std::string what = "cannot write attribute '" + name + "'";
  Handle a(H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), w.file, w.key,
           what);
  std::vector<const char*> p;
  for (const auto& v : values) p.push_back(v.c_str());
  if (n) check(H5Awrite(a, type, p.data()), w.file, w.key, what);
}

void write_int(hid_t object, const std::string& name, std::int64_t value, const Where& w) {
  Handle space(H5Screate(H5S_SCALAR));
  const std::string what = "cannot write attribute '" + name + "'";
  Handle a(H5Acreate2(object, name.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT), w.file,
           w.key, what);
  check(H5Awrite(a, H5T_NATIVE_INT64, &value), w.file, w.key, what);
}

void write_uint(hid_t object, const std::string& name, std::uint64_t value, const Where& w) {
  Handle space(H5Screate(H5S_SCALAR));
  const std::string what = "cannot write attribute '" + name + "'";
  Handle a(H5Acreate2(object, name.c_str(), H5T_STD_U64LE, space, H5P_DEFAULT, H5P_DEFAULT), w.file,
           w.key, what);
  check(H5Awrite(a, H5T_NATIVE_UINT64, &value), w.file, w.key, what);
}

std::string read_string(hid_t object, const std::string& name, const Where& w) {
  Handle a = open_attribute(object, name, H5T_STRING, "a string", w);
  if (element_count(a, name, w) != 1)
    fail(w.file, w.key, "attribute '" + name + "': expected one string");
  return read_string_values(a, true, name, w).front();
}

std::vector<std::string> read_strings(hid_t object, const std::string& name, const Where& w) {
  Handle a = open_attribute(object, name, H5T_STRING, "strings", w);
  return read_string_values(a, true, name, w);
}

std::int64_t read_int(hid_t object, const std::string& name, const Where& w) {
  Handle a = open_attribute(object, name, H5T_INTEGER, "an integer", w);
  if (element_count(a, name, w) != 1)
    fail(w.file, w.key, "attribute '" + name + "': expected one integer");
  std::int64_t v = 0;
  check(H5Aread(a, H5T_NATIVE_INT64, &v), w.file, w.key, "cannot read attribute '" + name + "'");
  return v;
}

std::uint64_t read_uint(hid_t object, const std::string& name, const Where& w) {
  Handle a = open_attribute(object, name, H5T_INTEGER, "an integer", w);
  if (element_count(a, name, w) != 1)
    fail(w.file, w.key, "attribute '" + name + "': expected one integer");
  std::uint64_t v = 0;
  check(H5Aread(a, H5T_NATIVE_UINT64, &v), w.file, w.key, "cannot read attribute '" + name + "'");
  return v;
}

void write_byte_strings(hid_t group, const std::string& name,
                        const std::vector<std::string>& values, const Where& w) {
  size_t width = 1;
  for (const auto& v : values) width = std::max(width, v.size());
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type, width);
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr));
  const std::string key = w.at(name);
  Handle d(H5Dcreate2(group, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
           w.file, key, "cannot create");
  std::vector<char> raw(width * n, '\0');
  for (size_t i = 0; i < values.size(); ++i)
    std::memcpy(&raw[i * width], values[i].data(), values[i].size());
  if (n)
    check(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()), w.file, key,
          "cannot write");
}

std::vector<std::string> read_byte_strings(hid_t group, const std::string& name, const Where& w) {
  const std::string key = w.at(name);
  Handle d(H5Dopen2(group, name.c_str(), H5P_DEFAULT), w.file, key, "cannot open");
  Handle type(H5Dget_type(d), w.file, key, "cannot read");
  if (H5Tget_class(type) != H5T_STRING)
    fail(w.file, key, "expected byte strings, found " + describe_type(type));
  Handle space(H5Dget_space(d), w.file, key, "cannot read");
  if (H5Sget_simple_extent_ndims(space) != 1) fail(w.file, key, "expected a 1-D array of names");
  return read_string_values(d, false, name, w);
}

void write_array(hid_t group, const std::string& name, Dtype t, const std::vector<hsize_t>& dims,
                 const void* data, const std::vector<hsize_t>& chunk, int gzip_level,
                 const Where& w) {
  const std::string key = w.at(name);
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  check(H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()), w.file, key,
        "bad chunk shape " + dims_text(chunk));
  // Deflate first so the checksum covers the bytes on disk and corruption is caught before
  // decompression.
  if (gzip_level > 0) check(H5Pset_deflate(dcpl, gzip_level), w.file, key, "cannot set gzip");
  check(H5Pset_fletcher32(dcpl), w.file, key, "cannot set checksums");
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl, 1);
  Handle d(H5Dcreate2(group, name.c_str(), type_info(t).stored, space, lcpl, dcpl, H5P_DEFAULT),
           w.file, key, "cannot create");
  check(H5Dwrite(d, native_type(t), H5S_ALL, H5S_ALL, H5P_DEFAULT, data), w.file, key,
        "cannot write");
}

ArrayShape array_shape(hid_t group, const std::string& name, const Where& w) {
  const std::string key = w.at(name);
  Handle d(H5Dopen2(group, name.c_str(), H5P_DEFAULT), w.file, key, "cannot open");
  ArrayShape s;
  s.type = Handle(H5Dget_type(d), w.file, key, "cannot read its type");
  Handle space(H5Dget_space(d), w.file, key, "cannot read its shape");
  int rank = H5Sget_simple_extent_ndims(space);
  s.dims.resize(rank > 0 ? rank : 0);
  if (rank > 0) H5Sget_simple_extent_dims(space, s.dims.data(), nullptr);
  return s;
}

void read_array(hid_t group, const std::string& name, Dtype t, void* out, const Where& w) {
  const std::string key = w.at(name);
  Handle d(H5Dopen2(group, name.c_str(), H5P_DEFAULT), w.file, key, "cannot open");
  check(H5Dread(d, native_type(t), H5S_ALL, H5S_ALL, H5P_DEFAULT, out), w.file, key,
        "cannot read the data");
}

}  // namespace tess::data
