// NumPy .npy reading and writing for the rays and hits files (docs/formats.md).
// Format: https://numpy.org/doc/stable/reference/generated/numpy.lib.format.html
#include "raycode/npy.hpp"

#include <fmt/format.h>

#include <bit>
#include <cstring>
#include <fstream>
#include <algorithm>

#include "raycode/core/error.hpp"
#include "raycode/file_io.hpp"

namespace raycode {
namespace {

static_assert(std::endian::native == std::endian::little, "the .npy files are little-endian");

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicLen = 6;
constexpr size_t kAlign = 64;            // numpy's ARRAY_ALIGN
constexpr size_t kGrowthDigits = 21;     // numpy's GROWTH_AXIS_MAX_DIGITS (numpy >= 1.24)

// A value of the Python literal subset numpy headers use: strings, True/False, integers,
// tuples and lists (both kept as a list), and the dict itself.
struct PyValue {
  enum Kind { Str, Bool, Int, List, Dict } kind = Str;
  std::string str;
  bool b = false;
  uint64_t i = 0;
  // List: the items; Dict: the values, keys[k] the key of items[k] (not pairs: std::pair needs
  // PyValue complete, which it is not inside its own definition; clang rejects it).
  std::vector<PyValue> items;
  std::vector<std::string> keys;
};

class LiteralParser {
 public:
  LiteralParser(std::string_view s, const std::string& what) : s_(s), what_(what) {}

  PyValue parse_top() {
    PyValue v = parse_value();
    skip_ws();
    if (pos_ != s_.size()) fail("trailing characters after the header dict");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const {
    throw Error(fmt::format("{}: malformed npy header ({})", what_, why));
  }
  void skip_ws() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r'))
      ++pos_;
  }
  char peek() {
    skip_ws();
    if (pos_ >= s_.size()) fail("unexpected end");
    return s_[pos_];
  }
  bool accept(char c) {
    if (peek() != c) return false;
    ++pos_;
    return true;
  }
  void expect(char c) {
    if (!accept(c)) fail(fmt::format("expected '{}'", c));
  }
  // Values nest (a list in a list ...); real headers nest two or three deep, and the depth
  // bound keeps a hostile header from overflowing the stack.
  static constexpr int kMaxDepth = 32;
  struct Nest {
    explicit Nest(LiteralParser& p) : p_(p) {
      if (++p_.depth_ > kMaxDepth) p_.fail(fmt::format("values nested more than {} deep", kMaxDepth));
    }
    ~Nest() { --p_.depth_; }
    LiteralParser& p_;
  };
  PyValue parse_value() {
    const Nest nest(*this);
    const char c = peek();
    if (c == '\'' || c == '"') return parse_string();
    if (c == '{') return parse_dict();
    if (c == '(' || c == '[') return parse_list(c == '(' ? ')' : ']');
    if (c >= '0' && c <= '9') return parse_int();
    if (s_.substr(pos_, 4) == "True") { pos_ += 4; PyValue v; v.kind = PyValue::Bool; v.b = true; return v; }
    if (s_.substr(pos_, 5) == "False") { pos_ += 5; PyValue v; v.kind = PyValue::Bool; return v; }
    fail(fmt::format("unexpected character '{}'", c));
  }
  PyValue parse_string() {
    const char q = s_[pos_++];
    PyValue v;
    while (pos_ < s_.size() && s_[pos_] != q) {
      if (s_[pos_] == '\\') fail("escapes are not supported");
      v.str += s_[pos_++];
    }
    if (pos_ >= s_.size()) fail("unterminated string");
    ++pos_;
    return v;
  }
  PyValue parse_int() {
    PyValue v;
    v.kind = PyValue::Int;
    while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') {
      const uint64_t d = uint64_t(s_[pos_++] - '0');
      if (v.i > (UINT64_MAX - d) / 10) fail("integer too large");
      v.i = v.i * 10 + d;
    }
    if (pos_ < s_.size() && s_[pos_] == 'L') ++pos_;  // Python 2 longs
    return v;
  }
  PyValue parse_list(char close) {
    ++pos_;
    PyValue v;
    v.kind = PyValue::List;
    while (!accept(close)) {
      v.items.push_back(parse_value());
      if (!accept(',')) {
        expect(close);
        break;
      }
    }
    return v;
  }
  PyValue parse_dict() {
    ++pos_;
    PyValue v;
    v.kind = PyValue::Dict;
    while (!accept('}')) {
      if (peek() != '\'' && peek() != '"') fail("dict key is not a string");
      std::string key = parse_string().str;
      expect(':');
      v.keys.push_back(std::move(key));
      v.items.push_back(parse_value());
      if (!accept(',')) {
        expect('}');
        break;
      }
    }
    return v;
  }

  std::string_view s_;
  const std::string& what_;
  size_t pos_ = 0;
  int depth_ = 0;
};

// The descr in numpy's canonical repr: "'<f4'" or "[('t', '<f4'), ...]".
std::string descr_repr(const PyValue& v, const std::string& what) {
  if (v.kind == PyValue::Str) return "'" + v.str + "'";
  if (v.kind != PyValue::List) throw Error(fmt::format("{}: npy header 'descr' is not a dtype", what));
  std::string s = "[";
  for (size_t k = 0; k < v.items.size(); ++k) {
    const PyValue& f = v.items[k];
    if (f.kind != PyValue::List || f.items.size() != 2 || f.items[0].kind != PyValue::Str ||
        f.items[1].kind != PyValue::Str)
      return "<unsupported structured dtype>";
    s += fmt::format("{}('{}', '{}')", k ? ", " : "", f.items[0].str, f.items[1].str);
  }
  return s + "]";
}

std::string shape_repr(const std::vector<uint64_t>& shape) {
  std::string s = "(";
  for (size_t k = 0; k < shape.size(); ++k) s += fmt::format("{}{}", k ? ", " : "", shape[k]);
  if (shape.size() == 1) s += ",";
  return s + ")";
}

// The element data of a decoded file after checking the size: exactly count * elem bytes.
void check_data_size(uint64_t have, uint64_t count, size_t elem, const std::string& what) {
  if (count > have / elem || have < count * elem)
    throw Error(fmt::format("{}: truncated npy data ({} bytes for {} elements of {} bytes)", what,
                            have, count, elem));
  if (have != count * elem)
    throw Error(fmt::format("{}: npy file has {} bytes after the data", what, have - count * elem));
}

std::string_view checked_data(std::string_view bytes, const NpyHeader& h, uint64_t count,
                              size_t elem, const std::string& what) {
  check_data_size(bytes.size() - h.data_offset, count, elem, what);
  return bytes.substr(h.data_offset, count * elem);
}

// The element counts the headers of the two files allow (their checks, in one place each).
uint64_t rays_count(const NpyHeader& h, const std::string& what) {
  if (h.descr != kRaysDescr)
    throw Error(fmt::format("{}: rays must have dtype float32 ('<f4'), not {}", what, h.descr));
  if (h.shape.size() != 2 || h.shape[1] != 8)
    throw Error(fmt::format("{}: rays must have shape (N, 8), not {}", what, shape_repr(h.shape)));
  if (h.fortran_order)
    throw Error(fmt::format("{}: rays must be in C order, not Fortran order", what));
  return h.shape[0];
}

uint64_t hits_count(const NpyHeader& h, const std::string& what) {
  if (h.descr != kHitsDescr)
    throw Error(fmt::format("{}: hits must have dtype {}, not {}", what, kHitsDescr, h.descr));
  if (h.shape.size() != 1)
    throw Error(fmt::format("{}: hits must have shape (N,), not {}", what, shape_repr(h.shape)));
  // A one-dimensional array is the same in either order.
  return h.shape[0];
}

// Query points: float32 (N, 3), C order (raycode query closest --points).
uint64_t points_count(const NpyHeader& h, const std::string& what) {
  if (h.descr != kRaysDescr)
    throw Error(fmt::format("{}: points must have dtype float32 ('<f4'), not {}", what, h.descr));
  if (h.shape.size() != 2 || h.shape[1] != 3)
    throw Error(fmt::format("{}: points must have shape (N, 3), not {}", what, shape_repr(h.shape)));
  if (h.fortran_order)
    throw Error(fmt::format("{}: points must be in C order, not Fortran order", what));
  return h.shape[0];
}

// Reads a .npy file in two steps: the preamble, then (once the header says how many elements
// and the file size agrees) the data straight into the array. Nothing is read from a file that
// is not regular (/dev/zero would never end) and nothing beyond what the header promises.
template <class T>
std::vector<T> read_npy_file(const std::filesystem::path& path,
                             uint64_t (*count_of)(const NpyHeader&, const std::string&)) {
  const std::string what = path.string();
  const uint64_t file_bytes = check_input_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open file", what));
  auto read_at = [&](std::string& buf, uint64_t from, uint64_t n) {
    buf.resize(size_t(n));
    in.seekg(std::streamoff(from));
    in.read(buf.data(), std::streamsize(n));
    if (uint64_t(in.gcount()) != n) throw Error(fmt::format("{}: read error", what));
  };
  // Magic, version and the header length first (a v2/v3 length has 4 bytes), then the header.
  std::string pre;
  read_at(pre, 0, std::min<uint64_t>(file_bytes, kMagicLen + 2 + 4));
  uint64_t header_end = pre.size();
  if (pre.size() >= kMagicLen + 2 + 2 && pre.compare(0, kMagicLen, kMagic, kMagicLen) == 0) {
    const size_t len_bytes = uint8_t(pre[6]) == 1 ? 2 : 4;
    uint64_t hlen = 0;
    for (size_t k = 0; k < len_bytes && 8 + k < pre.size(); ++k) hlen |= uint64_t(uint8_t(pre[8 + k])) << (8 * k);
    header_end = std::min<uint64_t>(file_bytes, kMagicLen + 2 + len_bytes + hlen);
  }
  read_at(pre, 0, header_end);
  const NpyHeader h = parse_npy_header(pre, what);
  const uint64_t count = count_of(h, what);
  check_data_size(file_bytes - h.data_offset, count, sizeof(T), what);
  std::vector<T> out(static_cast<size_t>(count));
  in.seekg(std::streamoff(h.data_offset));
  in.read(reinterpret_cast<char*>(out.data()), std::streamsize(count * sizeof(T)));
  if (uint64_t(in.gcount()) != count * sizeof(T)) throw Error(fmt::format("{}: read error", what));
  return out;
}

}  // namespace

std::string npy_header_v1(std::string_view descr, bool fortran_order,
                          const std::vector<uint64_t>& shape) {
  std::string dict = fmt::format("{{'descr': {}, 'fortran_order': {}, 'shape': {}, }}", descr,
                                 fortran_order ? "True" : "False", shape_repr(shape));
  // numpy leaves room for the growing axis to gain digits in place, then pads with spaces so
  // that magic + version + length + dict + '\n' is a multiple of 64.
  if (!shape.empty()) {
    const size_t digits = fmt::format("{}", shape[fortran_order ? shape.size() - 1 : 0]).size();
    if (digits < kGrowthDigits) dict.append(kGrowthDigits - digits, ' ');
  }
  const size_t prefix = kMagicLen + 2 + 2;
  const size_t total = (prefix + dict.size() + 1 + kAlign - 1) / kAlign * kAlign;
  dict.append(total - prefix - dict.size() - 1, ' ');
  dict += '\n';
  if (dict.size() > 0xFFFF) throw Error("npy: header too long for format version 1.0");
  std::string out(kMagic, kMagicLen);
  out += char(1);
  out += char(0);
  out += char(dict.size() & 0xFF);
  out += char(dict.size() >> 8);
  return out + dict;
}

NpyHeader parse_npy_header(std::string_view bytes, const std::string& what) {
  if (bytes.size() < kMagicLen + 2 || bytes.substr(0, kMagicLen) != std::string_view(kMagic, kMagicLen))
    throw Error(fmt::format("{}: not an npy file (no \\x93NUMPY magic)", what));
  NpyHeader h;
  h.major = uint8_t(bytes[6]);
  h.minor = uint8_t(bytes[7]);
  size_t len_bytes = 0;
  if (h.major == 1) len_bytes = 2;
  else if (h.major == 2 || h.major == 3) len_bytes = 4;
  else throw Error(fmt::format("{}: unsupported npy format version {}.{}", what, h.major, h.minor));
  const size_t prefix = kMagicLen + 2 + len_bytes;
  if (bytes.size() < prefix) throw Error(fmt::format("{}: truncated npy header", what));
  uint64_t hlen = 0;
  for (size_t k = 0; k < len_bytes; ++k) hlen |= uint64_t(uint8_t(bytes[8 + k])) << (8 * k);
  if (bytes.size() - prefix < hlen) throw Error(fmt::format("{}: truncated npy header", what));
  h.data_offset = prefix + hlen;
  const PyValue dict = LiteralParser(bytes.substr(prefix, hlen), what).parse_top();
  if (dict.kind != PyValue::Dict) throw Error(fmt::format("{}: npy header is not a dict", what));
  bool has_descr = false, has_order = false, has_shape = false;
  for (size_t e = 0; e < dict.keys.size(); ++e) {
    const std::string& key = dict.keys[e];
    const PyValue& v = dict.items[e];
    if (key == "descr") {
      h.descr = descr_repr(v, what);
      has_descr = true;
    } else if (key == "fortran_order") {
      if (v.kind != PyValue::Bool) throw Error(fmt::format("{}: npy 'fortran_order' is not a bool", what));
      h.fortran_order = v.b;
      has_order = true;
    } else if (key == "shape") {
      if (v.kind != PyValue::List) throw Error(fmt::format("{}: npy 'shape' is not a tuple", what));
      for (const PyValue& d : v.items) {
        if (d.kind != PyValue::Int) throw Error(fmt::format("{}: npy 'shape' holds a non-integer", what));
        h.shape.push_back(d.i);
      }
      has_shape = true;
    }
  }
  if (!has_descr || !has_order || !has_shape)
    throw Error(fmt::format("{}: npy header lacks 'descr', 'fortran_order' or 'shape'", what));
  return h;
}

std::string encode_rays_npy(const std::vector<Ray>& rays) {
  std::string out = npy_header_v1(kRaysDescr, false, {rays.size(), 8});
  out.append(reinterpret_cast<const char*>(rays.data()), rays.size() * sizeof(Ray));
  return out;
}

std::vector<Ray> decode_rays_npy(std::string_view bytes, const std::string& what) {
  const NpyHeader h = parse_npy_header(bytes, what);
  const std::string_view data = checked_data(bytes, h, rays_count(h, what), sizeof(Ray), what);
  std::vector<Ray> rays(h.shape[0]);
  if (!data.empty()) std::memcpy(rays.data(), data.data(), data.size());
  return rays;
}

std::string encode_hits_npy(const std::vector<Hit>& hits) {
  std::string out = npy_header_v1(kHitsDescr, false, {hits.size()});
  out.append(reinterpret_cast<const char*>(hits.data()), hits.size() * sizeof(Hit));
  return out;
}

std::vector<Hit> decode_hits_npy(std::string_view bytes, const std::string& what) {
  const NpyHeader h = parse_npy_header(bytes, what);
  const std::string_view data = checked_data(bytes, h, hits_count(h, what), sizeof(Hit), what);
  std::vector<Hit> hits(h.shape[0]);
  if (!data.empty()) std::memcpy(hits.data(), data.data(), data.size());
  return hits;
}

// Both files are written next to the target and renamed into place (write_file_atomic).

void write_rays_npy(const std::filesystem::path& path, const std::vector<Ray>& rays) {
  prepare_rays_npy(path, rays).commit();
}
PendingFile prepare_rays_npy(const std::filesystem::path& path, const std::vector<Ray>& rays) {
  const std::string head = npy_header_v1(kRaysDescr, false, {rays.size(), 8});
  return PendingFile(path, {head, {reinterpret_cast<const char*>(rays.data()), rays.size() * sizeof(Ray)}});
}
std::vector<Ray> read_rays_npy(const std::filesystem::path& path) { return read_npy_file<Ray>(path, rays_count); }
void write_hits_npy(const std::filesystem::path& path, const std::vector<Hit>& hits) {
  prepare_hits_npy(path, hits).commit();
}
PendingFile prepare_hits_npy(const std::filesystem::path& path, const std::vector<Hit>& hits) {
  const std::string head = npy_header_v1(kHitsDescr, false, {hits.size()});
  return PendingFile(path, {head, {reinterpret_cast<const char*>(hits.data()), hits.size() * sizeof(Hit)}});
}
std::vector<Hit> read_hits_npy(const std::filesystem::path& path) { return read_npy_file<Hit>(path, hits_count); }
std::vector<Vec3f> read_points_npy(const std::filesystem::path& path) {
  return read_npy_file<Vec3f>(path, points_count);
}

}  // namespace raycode
