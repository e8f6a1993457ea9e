#pragma once
// A small reader of the file formats raycode accepts, independent of assimp and of src/scene/:
// the second reading of the differential tests (test_scene_differential.cpp). It reads what the
// benchmark scenes and the generated files hold (OBJ v and f, convex polygons as fans; PLY
// ascii or binary little endian with scalar vertex properties and one face list; STL), numbers
// through strtof (correctly rounded), and throws std::runtime_error on anything else.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "raycode/geom/triangle.hpp"

namespace raycode::test {

inline float ref_float(const std::string& t) {
  char* end = nullptr;
  const float f = std::strtof(t.c_str(), &end);
  if (t.empty() || *end) throw std::runtime_error("not a number: " + t);
  return f;
}

inline std::vector<Triangle> ref_fan(const std::vector<Vec3f>& v, const std::vector<int64_t>& face) {
  std::vector<Triangle> out;
  for (size_t k = 2; k < face.size(); ++k) out.push_back({v[size_t(face[0])], v[size_t(face[k - 1])], v[size_t(face[k])]});
  return out;
}

inline std::vector<Triangle> ref_read_obj(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::vector<Vec3f> v;
  std::vector<Triangle> out;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string key, t;
    l >> key;
    if (key == "v") {
      std::string x, y, z;
      l >> x >> y >> z;
      v.push_back({ref_float(x), ref_float(y), ref_float(z)});
    } else if (key == "f") {
      std::vector<int64_t> face;
      while (l >> t) {
        const int64_t i = std::stoll(t.substr(0, t.find('/')));
        face.push_back(i < 0 ? int64_t(v.size()) + i : i - 1);
        if (face.back() < 0 || face.back() >= int64_t(v.size())) throw std::runtime_error("index out of range");
      }
      for (const Triangle& tri : ref_fan(v, face)) out.push_back(tri);
    }
  }
  return out;
}

inline std::vector<Triangle> ref_read_ply(const std::string& bytes) {
  const size_t end = bytes.find("end_header\n");
  if (end == std::string::npos) throw std::runtime_error("no end_header");
  std::istringstream head(bytes.substr(0, end));
  std::string line, format;
  struct Elem { std::string name; size_t count; std::vector<std::string> types, names; std::string list_count, list_item; };
  std::vector<Elem> elems;
  while (std::getline(head, line)) {
    std::istringstream l(line);
    std::string w;
    l >> w;
    if (w == "format") l >> format;
    else if (w == "element") { elems.push_back({}); l >> elems.back().name >> elems.back().count; }
    else if (w == "property") {
      std::string a, b, c;
      l >> a >> b;
      if (a == "list") { l >> c; elems.back().list_count = b; elems.back().list_item = c; }
      else { elems.back().types.push_back(a); elems.back().names.push_back(b); }
    }
  }
  size_t at = end + 11;
  auto size_of = [](const std::string& t) -> size_t {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "double" || t == "float64") return 8;
    return 4;
  };
  auto bin = [&](const std::string& t) -> double {
    if (at + size_of(t) > bytes.size()) throw std::runtime_error("cut");
    const char* p = bytes.data() + at;
    at += size_of(t);
    if (t == "float" || t == "float32") { float f; std::memcpy(&f, p, 4); return f; }
    if (t == "double" || t == "float64") { double d; std::memcpy(&d, p, 8); return d; }
    if (t == "uchar" || t == "uint8") return uint8_t(*p);
    if (t == "int" || t == "int32") { int32_t i; std::memcpy(&i, p, 4); return i; }
    if (t == "uint" || t == "uint32") { uint32_t i; std::memcpy(&i, p, 4); return i; }
    throw std::runtime_error("type " + t);
  };
  std::istringstream body(bytes.substr(at));
  std::vector<Vec3f> v;
  std::vector<Triangle> out;
  for (const Elem& e : elems)
    for (size_t i = 0; i < e.count; ++i) {
      if (e.name == "vertex") {
        float xyz[3] = {0, 0, 0};
        for (size_t p = 0; p < e.names.size(); ++p) {
          float f;
          if (format == "ascii") { std::string t; body >> t; f = ref_float(t); }
          else if (e.types[p] == "float" || e.types[p] == "float32") f = float(bin(e.types[p]));
          else throw std::runtime_error("vertex type");
          if (e.names[p] == "x") xyz[0] = f;
          if (e.names[p] == "y") xyz[1] = f;
          if (e.names[p] == "z") xyz[2] = f;
        }
        v.push_back({xyz[0], xyz[1], xyz[2]});
      } else if (e.name == "face") {
        if (!e.names.empty()) throw std::runtime_error("face scalars");
        std::vector<int64_t> face;
        size_t n;
        if (format == "ascii") body >> n; else n = size_t(bin(e.list_count));
        for (size_t k = 0; k < n; ++k) {
          int64_t ix;
          if (format == "ascii") body >> ix; else ix = int64_t(bin(e.list_item));
          if (ix < 0 || ix >= int64_t(v.size())) throw std::runtime_error("index");
          face.push_back(ix);
        }
        for (const Triangle& tri : ref_fan(v, face)) out.push_back(tri);
      } else {
        throw std::runtime_error("element " + e.name);
      }
    }
  return out;
}

inline std::vector<Triangle> ref_read_stl(const std::string& bytes) {
  std::vector<Triangle> out;
  if (bytes.size() >= 84) {
    uint32_t n;
    std::memcpy(&n, bytes.data() + 80, 4);
    if (uint64_t(n) * 50 + 84 == bytes.size()) {
      for (uint32_t i = 0; i < n; ++i) {
        float f[9];
        std::memcpy(f, bytes.data() + 84 + 50 * size_t(i) + 12, 36);
        out.push_back({{f[0], f[1], f[2]}, {f[3], f[4], f[5]}, {f[6], f[7], f[8]}});
      }
      return out;
    }
  }
  std::istringstream in(bytes);
  std::string w;
  std::vector<Vec3f> loop;
  while (in >> w)
    if (w == "vertex") {
      std::string x, y, z;
      in >> x >> y >> z;
      loop.push_back({ref_float(x), ref_float(y), ref_float(z)});
      if (loop.size() == 3) { out.push_back({loop[0], loop[1], loop[2]}); loop.clear(); }
    }
  return out;
}

}  // namespace raycode::test
