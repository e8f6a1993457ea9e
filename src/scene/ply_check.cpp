#include "scene/ply_check.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cstring>
#include <string_view>

#include "raycode/core/error.hpp"
#include "scene_detail.hpp"

namespace raycode::detail {
namespace {

// assimp takes the last of two properties of one name and reads a list-typed coordinate as 0, and
// a vertex without z as z = 0: each element's property names must be distinct, and the vertex
// element must have x, y and z, each a single value (PLY spec: "property TYPE NAME").
void check_ply_properties(const std::string& name, const PlyLayout& layout) {
  for (const PlyElement& e : layout.elements) {
    for (size_t a = 0; a < e.props.size(); ++a)
      for (size_t b = 0; b < a; ++b)
        if (e.props[a].name == e.props[b].name)
          throw Error(fmt::format("{}: PLY element '{}' declares property '{}' twice", name, e.name,
                                  one_line(e.props[a].name)));
    if (e.name != "vertex") continue;
    for (const char* axis : {"x", "y", "z"}) {
      const PlyProperty* p = nullptr;
      for (const PlyProperty& q : e.props)
        if (q.name == axis) p = &q;
      if (!p) throw Error(fmt::format("{}: PLY element 'vertex' has no property '{}'", name, axis));
      if (p->count_type >= 0)
        throw Error(fmt::format("{}: PLY vertex property '{}' is a list, not one coordinate", name, axis));
    }
  }
}

}  // namespace

// assimp's PLY reader loops forever on a header without "end_header" or with a line it does not
// know (seen: "property" run into binary bytes), and sizes its arrays by the element counts, so the
// header is checked here, line by line against the PLY grammar: a file that starts like PLY must
// end its header within the first MiB (headers are a few hundred bytes; a longer one is a broken
// file), and no element may count more instances than the file has bytes after the header.
// assimp also ends a line at '\r', '\0' or '\f' (and hangs on "comment a\relement ..."), so those
// are refused inside a line: the layout returned, which check_ply_body walks, is the one assimp
// reads. Returns no layout for a file that is not named .ply.
std::optional<PlyLayout> check_ply_header(const std::string& name, const char* data, size_t size,
                                          uint64_t file_bytes, const std::string& ext) {
  // assimp takes the magic in any case ("Ply"), so the check does too (the first line must be
  // "ply").
  auto lower = [&](size_t k) { return char(std::tolower(static_cast<unsigned char>(data[k]))); };
  if (ext != "ply") return std::nullopt;
  // assimp reads any file whose first 200 bytes hold the token "ply" as PLY (and hangs on what
  // follows a stray one), so a .ply file must start with the magic.
  if (size < 3 || lower(0) != 'p' || lower(1) != 'l' || lower(2) != 'y')
    throw Error(fmt::format("{}: not a PLY file (it must start with the line 'ply')", name));
  const std::string_view head(data, std::min<size_t>(size, size_t(1) << 20));
  if (head.find("end_header") == std::string_view::npos)
    throw Error(
        fmt::format("{}: PLY header without end_header (truncated or corrupted file)", name));
  auto bad = [&](size_t line, const char* why) {
    return Error(fmt::format("{}: malformed PLY header, line {}: {}", name, line, why));
  };
  auto type_of = [](std::string_view t) {
    for (int k = 0; k < int(std::size(kPlyTypes)); ++k)
      if (t == kPlyTypes[k].name) return k;
    return -1;
  };
  PlyLayout layout;
  size_t line_no = 0, count_line = 0;
  uint64_t max_count = 0;
  for (size_t at = 0; at < head.size();) {
    size_t eol = head.find('\n', at);
    if (eol == std::string_view::npos) eol = head.size();
    std::string_view line = head.substr(at, eol - at);
    at = eol + 1;
    ++line_no;
    while (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_of(std::string_view("\r\0\f", 3)) != std::string_view::npos)
      throw bad(line_no, "a carriage return, NUL or form feed inside the line");
    std::vector<std::string_view> w;
    for (size_t i = 0; i < line.size();) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
      if (j > i) w.push_back(line.substr(i, j - i));
      i = j;
    }
    if (line_no == 1) {
      if (w.size() != 1 || w[0] != "ply") throw bad(line_no, "the first line is not 'ply'");
      continue;
    }
    // assimp's header parser hangs on an empty header line (fuzz_mesh_ply).
    if (w.empty()) throw bad(line_no, "an empty line");
    if (w[0] == "end_header") {
      if (w.size() != 1) throw bad(line_no, "text after end_header");
      if (layout.elements.empty()) throw bad(line_no, "the header declares no element");
      if (max_count > file_bytes - std::min<uint64_t>(file_bytes, at))
        throw bad(count_line,
                  "the element count exceeds the bytes of data (truncated or corrupted file)");
      layout.body = std::min(at, size);
      layout.body_line = line_no + 1;
      return layout;
    }
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() != 3 ||
          (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian"))
        throw bad(line_no, "format is not ascii, binary_little_endian or binary_big_endian");
      layout.format = w[1] == "ascii" ? 'a' : w[1] == "binary_little_endian" ? 'l' : 'b';
    } else if (w[0] == "element") {
      if (w.size() != 3 || w[2].size() > 19 ||
          w[2].find_first_not_of("0123456789") != std::string_view::npos)
        throw bad(line_no, "expected 'element NAME COUNT'");
      const uint64_t n = std::stoull(std::string(w[2]));
      if (n > max_count) {
        max_count = n;
        count_line = line_no;
      }
      layout.elements.push_back({std::string(w[1]), n, {}});
    } else if (w[0] == "property") {
      const bool list = w.size() == 5 && w[1] == "list" && type_of(w[2]) >= 0 && type_of(w[3]) >= 0;
      if (!list && !(w.size() == 3 && type_of(w[1]) >= 0))
        throw bad(line_no, "expected 'property TYPE NAME' or 'property list TYPE TYPE NAME'");
      if (layout.elements.empty()) throw bad(line_no, "a property before any element");
      if (list && kPlyTypes[type_of(w[2])].kind == 'f')
        throw bad(line_no, "a list count of a floating-point type");
      layout.elements.back().props.push_back(
          list ? PlyProperty{std::string(w[4]), type_of(w[3]), type_of(w[2])}
               : PlyProperty{std::string(w[2]), type_of(w[1]), -1});
    } else {
      throw bad(line_no, "not a PLY header keyword");
    }
  }
  throw Error(fmt::format("{}: PLY header without end_header (truncated or corrupted file)", name));
}

namespace {

// Whether an ASCII token is a whole value of the type as assimp parses it (strtoul10, strtol10,
// fast_atoreal_move): anything else would leave assimp's cursor inside the token and shift the
// values after it, so that what it takes for a list count is not what this check walked.
bool is_ply_value(std::string_view t, char kind) {
  size_t i = 0;
  if (kind != 'u' && i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
  auto digits = [&] {
    const size_t from = i;
    while (i < t.size() && t[i] >= '0' && t[i] <= '9') ++i;
    return i - from;
  };
  if (kind != 'f') return digits() > 0 && i == t.size();
  auto word = [&](std::string_view w) {
    if (t.size() - i != w.size()) return false;
    for (size_t k = 0; k < w.size(); ++k)
      if (std::tolower((unsigned char)t[i + k]) != w[k]) return false;
    return true;
  };
  if (word("nan") || word("inf") || word("infinity")) return true;
  size_t mantissa = digits();
  if (i < t.size() && t[i] == '.') {
    ++i;
    mantissa += digits();
  }
  if (mantissa == 0) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  return i == t.size();
}

}  // namespace

// assimp's PLY reader sizes each list by its count before it reads an item (a misaligned ASCII
// body gave a count of 9999999999 and a 11 GB allocation), and at the end of an ASCII body it reads
// the last line again for every instance left. So the body is walked here as the header declares
// it, in one pass: a binary list must fit in the bytes left, an ASCII instance is one line (as
// assimp reads it) of exactly the values declared, each a whole number of its type, and the body
// must hold every instance. Errors name the element, the instance and, for a list, its count.
void check_ply_body(const std::string& name, const char* data, size_t size,
                    const PlyLayout& layout, const LoadLimits& limits) {
  size_t at = layout.body;
  // A polygon of n vertices gives n - 2 triangles: both are bounded before assimp sizes them.
  uint64_t triangles = 0;
  auto polygon = [&](const PlyElement& e, uint64_t i, const PlyProperty& p, uint64_t n) {
    if (e.name == "tristrips" && p.name == "vertex_indices") triangles += n >= 3 ? n - 2 : 0;
    if (e.name != "face" || (p.name != "vertex_indices" && p.name != "vertex_index")) return;
    if (n > limits.max_face_vertices)
      throw Error(fmt::format("{}: PLY face {} has {} vertices, more than the limit {} ($RAYCODE_MAX_FACE_VERTICES)",
                              name, i, n, limits.max_face_vertices));
    triangles += n >= 3 ? n - 2 : 0;
    if (triangles > limits.max_triangles)
      throw Error(fmt::format("{}: more than {} triangles ($RAYCODE_MAX_TRIANGLES)", name, limits.max_triangles));
  };
  auto where = [&](const PlyElement& e, uint64_t i) {
    return fmt::format("{}: PLY element '{}' instance {} of {}", name, e.name, i, e.count);
  };
  if (layout.format != 'a') {
    auto read_uint = [&](int type, bool* negative) {
      const PlyType& t = kPlyTypes[type];
      uint64_t v = 0;
      for (int k = 0; k < t.bytes; ++k) {
        const auto byte = uint8_t(data[at + (layout.format == 'l' ? t.bytes - 1 - k : k)]);
        v = v << 8 | byte;
      }
      *negative = t.kind == 's' && (v >> (8 * t.bytes - 1)) != 0;
      at += t.bytes;
      return v;
    };
    for (const PlyElement& e : layout.elements)
      for (uint64_t i = 0; i < e.count; ++i)
        for (const PlyProperty& p : e.props) {
          const int head = p.count_type >= 0 ? p.count_type : p.type;
          if (kPlyTypes[head].bytes > size - at)
            throw Error(where(e, i) + ": the file ends inside it (truncated file)");
          if (p.count_type < 0) {
            at += kPlyTypes[p.type].bytes;
            continue;
          }
          bool negative = false;
          const uint64_t n = read_uint(p.count_type, &negative);
          if (negative)
            throw Error(fmt::format("{}: list '{}' has a negative count (corrupted file)",
                                    where(e, i), p.name));
          const uint64_t item = kPlyTypes[p.type].bytes;
          if (n > (size - at) / item)
            throw Error(
                fmt::format("{}: list '{}' counts {} items of {} bytes, more than the {} bytes "
                            "left in the file "
                            "(truncated or corrupted file)",
                            where(e, i), p.name, n, item, size - at));
          polygon(e, i, p, n);
          at += size_t(n * item);
        }
    check_ply_properties(name, layout);
    return;
  }
  // Lines end at '\n' (after an optional '\r'); anything assimp would split differently is refused.
  size_t line_no = layout.body_line;
  std::vector<std::string_view> tokens;
  for (const PlyElement& e : layout.elements)
    for (uint64_t i = 0; i < e.count; ++i, ++line_no) {
      if (at >= size) throw Error(where(e, i) + ": the file ends before it (truncated file)");
      size_t eol = std::string_view(data + at, size - at).find('\n');
      eol = eol == std::string_view::npos ? size : at + eol;
      std::string_view line(data + at, eol - at);
      at = eol + 1;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      tokens.clear();
      for (size_t k = 0; k < line.size();) {
        const char c = line[k];
        if (c == '\r' || c == '\0' || c == '\f')
          throw Error(
              fmt::format("{}, line {}: a carriage return, NUL or form feed inside the line",
                          where(e, i), line_no));
        if (c == ' ' || c == '\t') {
          ++k;
          continue;
        }
        size_t j = k;
        while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r' &&
               line[j] != '\0' && line[j] != '\f')
          ++j;
        tokens.push_back(line.substr(k, j - k));
        k = j;
      }
      if (tokens.empty())
        throw Error(fmt::format("{}, line {}: an empty line (one line per instance)", where(e, i),
                                line_no));
      size_t t = 0;
      auto value = [&](int type, const PlyProperty& p) {
        if (t == tokens.size())
          throw Error(fmt::format(
              "{}, line {}: fewer values than the header declares (truncated or corrupted file)",
              where(e, i), line_no));
        const std::string_view v = tokens[t++];
        if (!is_ply_value(v, kPlyTypes[type].kind))
          throw Error(fmt::format("{}, line {}: '{}' of property '{}' is not a {} value",
                                  where(e, i), line_no, one_line(std::string(v.substr(0, 40))),
                                  p.name, kPlyTypes[type].name));
        return v;
      };
      for (const PlyProperty& p : e.props) {
        if (p.count_type < 0) {
          value(p.type, p);
          continue;
        }
        std::string_view c = value(p.count_type, p);
        if (c[0] == '-' && c.find_first_not_of("-0") != std::string_view::npos)
          throw Error(fmt::format("{}, line {}: list '{}' has a negative count (corrupted file)",
                                  where(e, i), line_no, p.name));
        const std::string_view count = c;
        if (c[0] == '+' || c[0] == '-') c.remove_prefix(1);
        const size_t left = tokens.size() - t;
        uint64_t n =
            c.size() > 18 ? ~uint64_t(0) : 0;  // 19 digits or more count more than any line
        for (size_t k = 0; k < c.size() && n != ~uint64_t(0); ++k)
          n = n * 10 + uint64_t(c[k] - '0');
        if (n > left)
          throw Error(fmt::format(
              "{}, line {}: list '{}' counts {} items, more than the {} values left on its "
              "line (corrupted or misaligned file)",
              where(e, i), line_no, p.name, one_line(std::string(count.substr(0, 40))), left));
        polygon(e, i, p, n);
        for (uint64_t k = 0; k < n; ++k) value(p.type, p);
      }
      if (t != tokens.size())
        throw Error(fmt::format(
            "{}, line {}: more values than the header declares (corrupted or misaligned file)",
            where(e, i), line_no));
    }
  check_ply_properties(name, layout);
}
}  // namespace raycode::detail
