// The strict glTF 2.0 check (format_checks.hpp), against the glTF 2.0 specification (Khronos,
// sections 3.6 "Binary data storage", 3.7 "Geometry", 4.4 "GLB file format"). assimp parses the
// JSON itself, so a JSON error is reported here in JSON's words (assimp says "No suitable reader
// found"), and everything that sizes an allocation or a read is checked before assimp sees it:
// every buffer holds its byteLength, every bufferView lies inside its buffer, every accessor's
// last element lies inside its bufferView with a stride no shorter than its element (assimp
// reads overlapping bytes otherwise), and the triangles the meshes make are bounded. Sparse
// accessors and required extensions are refused: nothing here could check what they give.
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <string_view>
#include <system_error>
#include <vector>

#include "raycode/core/error.hpp"
#include "scene/format_checks.hpp"

namespace raycode::detail {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

struct GltfChecker {
  const std::string& name;
  const json& doc;
  const LoadLimits& limits;

  [[noreturn]] void fail(const std::string& what) const { throw Error(fmt::format("{}: glTF: {}", name, what)); }

  const json& array(const char* key) const {
    static const json empty = json::array();
    if (!doc.contains(key)) return empty;
    if (!doc[key].is_array()) fail(fmt::format("'{}' is not an array", key));
    return doc[key];
  }

  // An unsigned integer member; `fallback` when absent and allowed (required: none).
  uint64_t uint(const json& o, const char* key, const std::string& where, const uint64_t* fallback = nullptr) const {
    if (!o.contains(key)) {
      if (!fallback) fail(fmt::format("{} has no '{}'", where, key));
      return *fallback;
    }
    const json& v = o[key];
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<int64_t>() >= 0))
      fail(fmt::format("{}: '{}' is not a non-negative integer", where, key));
    return v.get<uint64_t>();
  }

  uint64_t index(const json& o, const char* key, const std::string& where, size_t count) const {
    const uint64_t i = uint(o, key, where);
    if (i >= count) fail(fmt::format("{}: '{}' {} out of range ({} defined)", where, key, i, count));
    return i;
  }

  const json& object_at(const json& list, size_t i, const char* kind) const {
    if (!list[i].is_object()) fail(fmt::format("{} {} is not an object", kind, i));
    return list[i];
  }
};

uint64_t base64_bytes(std::string_view b64) {
  size_t n = b64.size();
  if (n % 4 != 0) return UINT64_MAX;
  size_t pad = 0;
  while (pad < 2 && n > pad && b64[n - 1 - pad] == '=') ++pad;
  for (size_t i = 0; i < n - pad; ++i) {
    const char c = b64[i];
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '/')) return UINT64_MAX;
  }
  return n / 4 * 3 - pad;
}

}  // namespace

void check_gltf(const std::string& name, const char* data, size_t size, bool binary, const fs::path& dir,
                const LoadLimits& limits) {
  std::string_view text(data, size);
  uint64_t bin_bytes = 0;
  bool has_bin = false;
  if (binary) {
    // GLB: a 12-byte header (magic "glTF", version 2, total length), a JSON chunk, an optional
    // BIN chunk; chunks are 8-byte headers (length, type) and 4-byte aligned (spec 4.4).
    auto u32 = [&](size_t at) {
      uint32_t v;
      std::memcpy(&v, data + at, 4);
      return v;
    };
    if (size < 20 || std::memcmp(data, "glTF", 4) != 0) throw Error(fmt::format("{}: not a GLB file (no glTF magic)", name));
    if (u32(4) != 2) throw Error(fmt::format("{}: GLB version {} (raycode reads glTF 2.0)", name, u32(4)));
    if (u32(8) != size)
      throw Error(fmt::format("{}: GLB header says {} bytes, the file has {} (truncated or corrupted file)", name, u32(8), size));
    const uint64_t json_len = u32(12);
    if (u32(16) != 0x4E4F534Au || json_len > size - 20)
      throw Error(fmt::format("{}: GLB: the first chunk is not a complete JSON chunk", name));
    text = std::string_view(data + 20, size_t(json_len));
    const uint64_t next = 20 + json_len;
    if (next + 8 <= size) {
      if (u32(size_t(next) + 4) != 0x004E4942u) throw Error(fmt::format("{}: GLB: the second chunk is not BIN", name));
      bin_bytes = u32(size_t(next));
      if (bin_bytes > size - next - 8) throw Error(fmt::format("{}: GLB: the BIN chunk is cut off (truncated file)", name));
      has_bin = true;
    } else if (next != size) {
      throw Error(fmt::format("{}: GLB: {} stray bytes after the JSON chunk", name, size - next));
    }
  }
  // assimp's JSON parser (RapidJSON) recurses per nesting level, so deep nesting would overflow
  // its stack: no glTF object nests deeper than a few levels, extras included in practice.
  constexpr int kMaxDepth = 64;
  json doc;
  try {
    doc = json::parse(text.begin(), text.end(), [&](int depth, json::parse_event_t, json&) {
      if (depth > kMaxDepth) throw Error(fmt::format("{}: glTF JSON nests deeper than {} levels", name, kMaxDepth));
      return true;
    });
  } catch (const json::exception& e) {
    throw Error(fmt::format("{}: glTF JSON error: {}", name, e.what()));
  }
  GltfChecker c{name, doc, limits};
  if (!doc.is_object()) c.fail("the JSON is not an object");
  if (!doc.contains("asset") || !doc["asset"].is_object() || doc["asset"].value("version", json()) != "2.0")
    c.fail("asset.version is not \"2.0\" (raycode reads glTF 2.0)");
  if (doc.contains("extensionsRequired") && !doc["extensionsRequired"].empty())
    c.fail("requires extensions, which raycode does not read");

  const json& buffers = c.array("buffers");
  std::vector<uint64_t> buffer_len(buffers.size());
  for (size_t i = 0; i < buffers.size(); ++i) {
    const json& b = c.object_at(buffers, i, "buffer");
    const std::string where = fmt::format("buffer {}", i);
    const uint64_t len = c.uint(b, "byteLength", where);
    buffer_len[i] = len;
    uint64_t have = 0;
    if (!b.contains("uri")) {
      if (!binary || i != 0 || !has_bin) c.fail(where + " has no uri and is not a GLB's BIN chunk");
      have = bin_bytes;
    } else {
      if (!b["uri"].is_string()) c.fail(where + ": 'uri' is not a string");
      const std::string uri = b["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) {
        const size_t comma = uri.find(',');
        if (comma == std::string::npos || comma < 12 || uri.compare(comma - 7, 7, ";base64") != 0)
          c.fail(where + ": a data uri that is not base64");
        have = base64_bytes(std::string_view(uri).substr(comma + 1));
        if (have == UINT64_MAX) c.fail(where + ": malformed base64 data");
      } else {
        if (uri.find(':') != std::string::npos || uri.find('%') != std::string::npos || uri.empty())
          c.fail(fmt::format("{}: uri '{}' is not a plain relative file name", where, uri.substr(0, 80)));
        std::error_code ec;
        const fs::path file = dir / uri;
        const fs::file_status st = fs::status(file, ec);
        if (!fs::exists(st)) c.fail(fmt::format("{}: {}: no such file", where, file.string()));
        if (!fs::is_regular_file(st)) c.fail(fmt::format("{}: {} is not a regular file", where, file.string()));
        have = fs::file_size(file, ec);
        if (ec) c.fail(fmt::format("{}: {}: {}", where, file.string(), ec.message()));
      }
    }
    if (len > have)
      c.fail(fmt::format("{} claims {} bytes and holds {} (truncated or corrupted file)", where, len, have));
  }

  const json& views = c.array("bufferViews");
  struct View {
    uint64_t length, stride;
  };
  std::vector<View> view(views.size());
  for (size_t i = 0; i < views.size(); ++i) {
    const json& v = c.object_at(views, i, "bufferView");
    const std::string where = fmt::format("bufferView {}", i);
    const uint64_t b = c.index(v, "buffer", where, buffers.size());
    const uint64_t zero = 0;
    const uint64_t off = c.uint(v, "byteOffset", where, &zero);
    const uint64_t len = c.uint(v, "byteLength", where);
    if (len == 0 || off > buffer_len[b] || len > buffer_len[b] - off)
      c.fail(fmt::format("{} (offset {}, {} bytes) lies outside buffer {} of {} bytes", where, off, len, b, buffer_len[b]));
    const uint64_t stride = c.uint(v, "byteStride", where, &zero);
    if (v.contains("byteStride") && (stride < 4 || stride > 252 || stride % 4 != 0))
      c.fail(fmt::format("{}: byteStride {} (the spec allows 4 to 252, a multiple of 4)", where, stride));
    view[i] = {len, stride};
  }

  const json& accessors = c.array("accessors");
  struct Accessor {
    uint64_t count, components, component_type;
  };
  std::vector<Accessor> acc(accessors.size());
  for (size_t i = 0; i < accessors.size(); ++i) {
    const json& a = c.object_at(accessors, i, "accessor");
    const std::string where = fmt::format("accessor {}", i);
    const uint64_t ct = c.uint(a, "componentType", where);
    const uint64_t csize = ct == 5120 || ct == 5121 ? 1 : ct == 5122 || ct == 5123 ? 2 : ct == 5125 || ct == 5126 ? 4 : 0;
    if (!csize) c.fail(fmt::format("{}: componentType {} is not one of glTF's", where, ct));
    const std::string type = a.contains("type") && a["type"].is_string() ? a["type"].get<std::string>() : "";
    const uint64_t ncomp = type == "SCALAR" ? 1 : type == "VEC2" ? 2 : type == "VEC3" ? 3 : type == "VEC4" ? 4
                         : type == "MAT2" ? 4 : type == "MAT3" ? 9 : type == "MAT4" ? 16 : 0;
    if (!ncomp) c.fail(where + ": 'type' is not SCALAR, VEC2..VEC4 or MAT2..MAT4");
    if (type.rfind("MAT", 0) == 0 && csize < 4) c.fail(where + ": a matrix of 1- or 2-byte components (column padding)");
    const uint64_t count = c.uint(a, "count", where);
    if (count == 0) c.fail(where + ": count 0");
    if (a.contains("sparse")) c.fail(where + ": sparse accessors are not read by raycode");
    if (!a.contains("bufferView")) c.fail(where + " has no bufferView (all zeros), which raycode does not read");
    const uint64_t vi = c.index(a, "bufferView", where, views.size());
    const uint64_t zero = 0;
    const uint64_t off = c.uint(a, "byteOffset", where, &zero);
    const uint64_t elem = csize * ncomp;
    const uint64_t stride = view[vi].stride ? view[vi].stride : elem;
    if (off % csize != 0) c.fail(fmt::format("{}: byteOffset {} is not a multiple of its component size", where, off));
    if (stride < elem)
      c.fail(fmt::format("{}: bufferView {} has byteStride {}, shorter than its element of {} bytes", where, vi, stride, elem));
    if (count > view[vi].length || off > view[vi].length || (count - 1) * stride + elem > view[vi].length - off)
      c.fail(fmt::format("{}: {} elements of {} bytes (stride {}, offset {}) do not fit in bufferView {} of {} bytes",
                         where, count, elem, stride, off, vi, view[vi].length));
    acc[i] = {count, ncomp, ct};
  }

  const json& meshes = c.array("meshes");
  std::vector<uint64_t> mesh_tris(meshes.size());
  for (size_t m = 0; m < meshes.size(); ++m) {
    const json& mesh = c.object_at(meshes, m, "mesh");
    if (!mesh.contains("primitives") || !mesh["primitives"].is_array() || mesh["primitives"].empty())
      c.fail(fmt::format("mesh {} has no primitives", m));
    for (size_t p = 0; p < mesh["primitives"].size(); ++p) {
      const json& prim = mesh["primitives"][p];
      const std::string where = fmt::format("mesh {} primitive {}", m, p);
      if (!prim.is_object() || !prim.contains("attributes") || !prim["attributes"].is_object())
        c.fail(where + " has no attributes");
      const uint64_t four = 4;
      const uint64_t mode = c.uint(prim, "mode", where, &four);
      if (mode > 6) c.fail(fmt::format("{}: mode {} is not one of glTF's", where, mode));
      const json& attrs = prim["attributes"];
      for (auto it = attrs.begin(); it != attrs.end(); ++it)
        if (!it.value().is_number_unsigned() || it.value().get<uint64_t>() >= acc.size())
          c.fail(fmt::format("{}: attribute {} is not an accessor index", where, it.key()));
      if (!attrs.contains("POSITION")) c.fail(where + " has no POSITION");
      const Accessor& pos = acc[attrs["POSITION"].get<uint64_t>()];
      if (pos.components != 3 || pos.component_type != 5126) c.fail(where + ": POSITION is not VEC3 of float");
      uint64_t n = pos.count;
      if (prim.contains("indices")) {
        const Accessor& ix = acc[c.index(prim, "indices", where, acc.size())];
        if (ix.components != 1 || (ix.component_type != 5121 && ix.component_type != 5123 && ix.component_type != 5125))
          c.fail(where + ": indices are not SCALAR of unsigned byte, short or int");
        n = ix.count;
      }
      if (mode == 4 && n % 3 != 0) c.fail(fmt::format("{}: {} vertices do not make whole triangles", where, n));
      mesh_tris[m] += mode == 4 ? n / 3 : mode >= 5 && n >= 3 ? n - 2 : 0;
    }
  }

  // Nodes form disjoint trees (spec 3.5.3): each node has at most one parent, so a triangle is
  // emitted at most once per node that names its mesh, and the bound below is the sum over nodes.
  const json& nodes = c.array("nodes");
  std::vector<char> has_parent(nodes.size(), 0);
  uint64_t triangles = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const json& nd = c.object_at(nodes, i, "node");
    const std::string where = fmt::format("node {}", i);
    if (nd.contains("mesh")) triangles += mesh_tris[c.index(nd, "mesh", where, meshes.size())];
    if (nd.contains("children")) {
      if (!nd["children"].is_array()) c.fail(where + ": 'children' is not an array");
      for (const json& ch : nd["children"]) {
        if (!ch.is_number_unsigned() || ch.get<uint64_t>() >= nodes.size() || ch.get<uint64_t>() == i)
          c.fail(where + ": a child that is not another node's index");
        if (has_parent[ch.get<size_t>()]++) c.fail(fmt::format("node {} has two parents (nodes must form trees)", ch.get<size_t>()));
      }
    }
    if (nd.contains("matrix") && (!nd["matrix"].is_array() || nd["matrix"].size() != 16))
      c.fail(where + ": 'matrix' is not 16 numbers");
  }
  // A cycle needs every node on it to have a parent; with at most one parent each, a walk up from
  // any node ends at a root within nodes.size() steps or never.
  std::vector<int64_t> parent(nodes.size(), -1);
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].contains("children"))
      for (const json& ch : nodes[i]["children"]) parent[ch.get<size_t>()] = int64_t(i);
  std::vector<char> state(nodes.size(), 0);  // 1: on the current walk, 2: reaches a root
  for (size_t i = 0; i < nodes.size(); ++i) {
    std::vector<size_t> walk;
    int64_t k = int64_t(i);
    while (k >= 0 && state[size_t(k)] == 0) {
      state[size_t(k)] = 1;
      walk.push_back(size_t(k));
      k = parent[size_t(k)];
    }
    if (k >= 0 && state[size_t(k)] == 1) c.fail(fmt::format("node {} is its own ancestor (nodes must form trees)", k));
    for (size_t w : walk) state[w] = 2;
  }
  const json& scenes = c.array("scenes");
  for (size_t s = 0; s < scenes.size(); ++s) {
    const json& sc = c.object_at(scenes, s, "scene");
    if (sc.contains("nodes"))
      for (const json& n : sc["nodes"])
        if (!n.is_number_unsigned() || n.get<uint64_t>() >= nodes.size()) c.fail(fmt::format("scene {}: a node out of range", s));
  }
  if (doc.contains("scene")) c.index(doc, "scene", "the document", scenes.size());
  if (triangles == 0) throw Error(fmt::format("no triangles in {}", name));
  if (triangles > limits.max_triangles)
    c.fail(fmt::format("more than {} triangles ($RAYCODE_MAX_TRIANGLES)", limits.max_triangles));
}

}  // namespace raycode::detail
