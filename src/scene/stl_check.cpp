// The strict STL check (format_checks.hpp). assimp takes a file as binary STL exactly when its
// size is 84 + 50 × the facet count at offset 80, so that is checked first, the same way; any
// other file must be ASCII STL as the format's grammar (3D Systems, "StereoLithography Interface
// Specification", 1989) has it: solid [name], then facets of "facet normal n n n / outer loop /
// vertex x y z (three times) / endloop / endfacet", then endsolid [name]. assimp's ASCII reader
// skips bytes it does not know one at a time (and so finds keywords inside words), so nothing
// else is allowed.
#include <cstdint>
#include <cctype>
#include <cstring>
#include <fmt/format.h>
#include <string_view>

#include "raycode/core/error.hpp"
#include "scene/format_checks.hpp"

namespace raycode::detail {
namespace {

using sv = std::string_view;

struct Tokens {
  const char* data;
  size_t size, at = 0;
  uint64_t line = 1;
  // The next whitespace-separated token, empty at the end; counts lines.
  sv next() {
    while (at < size && (data[at] == ' ' || data[at] == '\t' || data[at] == '\r' || data[at] == '\n')) {
      if (data[at] == '\n') ++line;
      ++at;
    }
    const size_t s = at;
    while (at < size && !(data[at] == ' ' || data[at] == '\t' || data[at] == '\r' || data[at] == '\n')) ++at;
    return sv(data + s, at - s);
  }
  // Whether the rest of the current line is blank (the solid's name is one token or none).
  sv name_on_line() {
    while (at < size && (data[at] == ' ' || data[at] == '\t')) ++at;
    if (at == size || data[at] == '\r' || data[at] == '\n') return {};
    return next();
  }
};

bool name_token(sv t) {
  for (char c : t)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}

}  // namespace

void check_stl(const std::string& name, const char* data, size_t size, const LoadLimits& limits) {
  if (size >= 84) {
    uint32_t n = 0;
    std::memcpy(&n, data + 80, 4);  // little endian, as the spec and assimp read it
    if (uint64_t(n) * 50 + 84 == size) {
      if (n == 0) throw Error(fmt::format("no triangles in {}", name));
      if (n > limits.max_triangles)
        throw Error(fmt::format("{}: more than {} triangles ($RAYCODE_MAX_TRIANGLES)", name, limits.max_triangles));
      return;
    }
  }
  for (size_t i = 0; i < size; ++i) {
    const auto c = static_cast<unsigned char>(data[i]);
    if (c >= 0x7f || (c < 0x20 && c != '\t' && c != '\r' && c != '\n'))
      throw Error(fmt::format(
          "{}: neither binary STL (84 + 50 bytes per facet) nor ASCII STL (byte 0x{:02x} at {})", name, unsigned(c), i));
  }
  Tokens t{data, size};
  auto fail = [&](const std::string& what) { throw Error(fmt::format("{}: line {}: {}", name, t.line, what)); };
  auto expect = [&](sv word) {
    const sv w = t.next();
    if (w != word) fail(fmt::format("expected '{}', found '{}'", word, w.substr(0, 40)));
  };
  auto numbers = [&](const char* what) {
    for (int k = 0; k < 3; ++k) {
      const sv w = t.next();
      if (!decimal_number(w)) fail(fmt::format("'{}' is not a decimal number ({})", w.substr(0, 40), what));
    }
  };
  uint64_t facets = 0;
  sv w = t.next();
  if (w != "solid") fail("neither binary STL (84 + 50 bytes per facet) nor ASCII STL (starts with 'solid')");
  for (;;) {
    if (!name_token(t.name_on_line())) fail("a solid's name must be one word of letters, digits, '_', '-', '.'");
    for (w = t.next(); w == "facet"; w = t.next()) {
      expect("normal");
      numbers("normal");
      expect("outer");
      expect("loop");
      for (int k = 0; k < 3; ++k) {
        expect("vertex");
        numbers("vertex");
      }
      expect("endloop");
      expect("endfacet");
      if (++facets > limits.max_triangles)
        fail(fmt::format("more than {} triangles ($RAYCODE_MAX_TRIANGLES)", limits.max_triangles));
    }
    if (w != "endsolid") fail(fmt::format("expected 'facet' or 'endsolid', found '{}'", w.substr(0, 40)));
    if (!name_token(t.name_on_line())) fail("a solid's name must be one word of letters, digits, '_', '-', '.'");
    w = t.next();
    if (w.empty()) break;
    if (w != "solid") fail(fmt::format("expected 'solid' or the end, found '{}'", w.substr(0, 40)));
  }
  if (facets == 0) throw Error(fmt::format("no triangles in {}", name));
}

}  // namespace raycode::detail
