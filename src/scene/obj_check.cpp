// The strict OBJ check (format_checks.hpp). The grammar is that of the Wavefront OBJ spec
// (Appendix B1 of the Advanced Visualizer manual) for polygonal geometry, less what assimp does
// not read the same way every time:
// - a line is ASCII up to "\n" (a "\r" before it is allowed): no NUL, no control byte, no
//   byte-order mark (assimp drops the first line with it, so every later index shifts), no "\"
//   continuation;
// - a number is decimal, [+-]digits[.[digits]][(e|E)[+-]digits] (assimp does not count ".5" as
//   a number of a vertex, and reads
//   hex floats as 0 and stops "1.5.5" at 1.5, so both are errors here, as are nan and inf;
// - v has x y z, x y z 1 or x y z r g b (assimp divides by w; only w = 1 keeps the bits); vt has
//   1 to 3 numbers, vn exactly 3;
// - an index is a non-zero integer in range of what precedes it (the spec: a negative index
//   counts back from the last vertex); a face has 3 to max_face_vertices vertices, each
//   v, v/vt, v//vn or v/vt/vn;
// - o, g, usemtl and mtllib take names, s takes off, on or an integer; '#' starts a comment only
//   at the start of a line; every other statement (free-form curves and surfaces, vp, mg, ...)
//   is refused by name.
#include <array>
#include <cstdint>
#include <cstring>
#include <fmt/format.h>
#include <string_view>
#include <vector>

#include "raycode/core/error.hpp"
#include "scene/format_checks.hpp"

namespace raycode::detail {
namespace {

using sv = std::string_view;

bool digit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

bool decimal_number(sv t) {
  size_t i = 0;
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
  // At least one digit before the point: assimp's OBJ reader counts a vertex's numbers by their
  // first character, and ".5" is not counted as one.
  size_t digits = 0;
  while (i < t.size() && digit(t[i])) ++i, ++digits;
  if (digits == 0) return false;
  if (i < t.size() && t[i] == '.') {
    ++i;
    while (i < t.size() && digit(t[i])) ++i;
  }
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    size_t e = 0;
    while (i < t.size() && digit(t[i])) ++i, ++e;
    if (e == 0) return false;
  }
  return i == t.size();
}

namespace {

struct ObjChecker {
  const std::string& name;
  const LoadLimits& limits;
  uint64_t line = 0;
  uint64_t v = 0, vt = 0, vn = 0, groups = 0, triangles = 0;

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(fmt::format("{}: line {}: {}", name, line, what));
  }

  static sv shown(sv t) { return t.size() > 40 ? t.substr(0, 40) : t; }

  void number(sv t, const char* what) const {
    if (!decimal_number(t))
      fail(fmt::format("'{}' is not a decimal number ({})", shown(t), what));
  }

  // One index of a face, line or point: non-zero, within the `count` elements defined so far.
  void index(sv t, uint64_t count, const char* what) const {
    size_t i = 0;
    const bool neg = !t.empty() && t[0] == '-';
    if (neg) ++i;
    uint64_t x = 0;
    if (i == t.size()) fail(fmt::format("'{}' is not an index ({})", shown(t), what));
    for (; i < t.size(); ++i) {
      if (!digit(t[i])) fail(fmt::format("'{}' is not an index ({})", shown(t), what));
      x = x * 10 + uint64_t(t[i] - '0');
      if (x > (uint64_t(1) << 40)) break;
    }
    if (x == 0) fail(fmt::format("index 0 ({}); OBJ indices start at 1", what));
    if (x > count)
      fail(fmt::format("{} index {}{} out of range: {} defined so far", what, neg ? "-" : "", x, count));
  }

  // v, v/vt, v//vn or v/vt/vn.
  void vertex_ref(sv t, bool allow_normal) const {
    const size_t s1 = t.find('/');
    index(t.substr(0, s1), v, "vertex");
    if (s1 == sv::npos) return;
    const sv rest = t.substr(s1 + 1);
    const size_t s2 = rest.find('/');
    const sv tex = rest.substr(0, s2);
    if (!tex.empty()) index(tex, vt, "texture coordinate");
    if (s2 == sv::npos) {
      if (tex.empty()) fail(fmt::format("'{}' is not a face vertex (v, v/vt, v//vn or v/vt/vn)", shown(t)));
      return;
    }
    const sv nor = rest.substr(s2 + 1);
    if (!allow_normal || nor.empty() || nor.find('/') != sv::npos)
      fail(fmt::format("'{}' is not a face vertex (v, v/vt, v//vn or v/vt/vn)", shown(t)));
    index(nor, vn, "normal");
  }

  void statement(sv key, const sv* tok, size_t n) {
    if (key == "v") {
      if (n != 3 && n != 4 && n != 6)
        fail(fmt::format("a vertex has {} number{}; raycode reads x y z, x y z 1 or x y z r g b", n,
                         n == 1 ? "" : "s"));
      for (size_t i = 0; i < n; ++i) number(tok[i], "vertex");
      if (n == 4 && tok[3] != "1" && tok[3] != "1.0")
        fail(fmt::format("vertex weight '{}': only w = 1 is read exactly", shown(tok[3])));
      ++v;
    } else if (key == "vt") {
      if (n < 1 || n > 3) fail(fmt::format("a texture coordinate has {} numbers (1 to 3)", n));
      for (size_t i = 0; i < n; ++i) number(tok[i], "texture coordinate");
      ++vt;
    } else if (key == "vn") {
      if (n != 3) fail(fmt::format("a normal has {} number{} (3)", n, n == 1 ? "" : "s"));
      for (size_t i = 0; i < n; ++i) number(tok[i], "normal");
      ++vn;
    } else if (key == "f") {
      if (n < 3) fail(fmt::format("a face has {} vert{} (at least 3)", n, n == 1 ? "ex" : "ices"));
      if (n > limits.max_face_vertices)
        fail(fmt::format("a face has {} vertices, more than the limit {} ($RAYCODE_MAX_FACE_VERTICES)", n,
                         limits.max_face_vertices));
      for (size_t i = 0; i < n; ++i) vertex_ref(tok[i], true);
      triangles += n - 2;
      if (triangles > limits.max_triangles)
        fail(fmt::format("more than {} triangles ($RAYCODE_MAX_TRIANGLES)", limits.max_triangles));
    } else if (key == "l" || key == "p") {
      if (n < (key == "l" ? 2u : 1u)) fail(fmt::format("'{}' with {} vertices", key, n));
      for (size_t i = 0; i < n; ++i) {
        if (key == "p") index(tok[i], v, "vertex");
        else vertex_ref(tok[i], false);
      }
    } else if (key == "o" || key == "g" || key == "usemtl") {
      if (n == 0 && key != "g") fail(fmt::format("'{}' without a name", key));
      if (++groups > limits.max_groups)
        fail(fmt::format("more than {} o/g/usemtl statements ($RAYCODE_MAX_GROUPS)", limits.max_groups));
    } else if (key == "mtllib") {
      if (n == 0) fail("'mtllib' without a file name");
    } else if (key == "s") {
      if (n != 1) fail("'s' takes one value (off, on or a group number)");
      if (tok[0] != "off" && tok[0] != "on" && tok[0] != "0") index(tok[0], UINT64_MAX, "smoothing group");
    } else {
      fail(fmt::format("statement '{}' is not read by raycode (docs/formats.md lists the OBJ subset)", shown(key)));
    }
  }

  void run(const char* data, size_t size) {
    if (size >= 3 && std::memcmp(data, "\xEF\xBB\xBF", 3) == 0)
      throw Error(fmt::format("{}: line 1: starts with a UTF-8 byte-order mark (save the file without it)", name));
    constexpr size_t kMaxTokens = 64;
    sv tok[kMaxTokens + 1];
    std::vector<sv> many;
    // One pass over the bytes, classed by kClass: 0 a token's byte, 1 a blank, 2 the line end,
    // 3 a carriage return (allowed only before the line end), 4 a control byte (refused).
    static constexpr std::array<uint8_t, 256> kClass = [] {
      std::array<uint8_t, 256> t{};
      for (int c = 0; c < 0x20; ++c) t[size_t(c)] = 4;
      t[0x7f] = 4;
      t[' '] = t['\t'] = 1;
      t['\n'] = 2;
      t['\r'] = 3;
      return t;
    }();
    auto cls = [&](size_t k) { return kClass[static_cast<unsigned char>(data[k])]; };
    auto bad_byte = [&](size_t k) {
      fail(fmt::format("garbage content: control byte 0x{:02x} (binary data in a text .obj file)",
                       unsigned(static_cast<unsigned char>(data[k]))));
    };
    size_t at = 0;
    while (at < size) {
      ++line;
      // Split into the keyword and its arguments; long faces spill into `many`. A comment's
      // bytes are checked too, not kept.
      size_t n = 0, i = at;
      many.clear();
      sv key;
      bool comment = false;
      char last = 0;
      for (;;) {
        while (i < size && cls(i) == 1) ++i;
        if (i == size) break;
        const uint8_t c = cls(i);
        if (c == 2) break;
        if (c == 3) {
          if (i + 1 == size || data[i + 1] == '\n') {
            ++i;
            break;
          }
          bad_byte(i);
        }
        if (c == 4) bad_byte(i);
        const size_t s = i;
        while (i < size && cls(i) == 0) ++i;
        const sv t(data + s, i - s);
        last = data[i - 1];
        if (key.empty()) {
          key = t;
          comment = t[0] == '#';
        } else if (comment) {
        } else if (n < kMaxTokens) {
          tok[n++] = t;
        } else {
          if (many.empty()) many.assign(tok, tok + n);
          many.push_back(t);
        }
      }
      at = i < size ? i + 1 : size;
      if (key.empty() || comment) continue;
      if (last == '\\') fail("line continuation '\\' is not read by raycode");
      if (many.empty()) statement(key, tok, n);
      else statement(key, many.data(), many.size());
    }
  }
};

}  // namespace

void check_obj(const std::string& name, const char* data, size_t size, const LoadLimits& limits) {
  ObjChecker c{name, limits};
  c.run(data, size);
  if (c.triangles == 0) throw Error(fmt::format("no triangles in {}", name));
}

}  // namespace raycode::detail
