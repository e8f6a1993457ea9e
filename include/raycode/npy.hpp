#pragma once
// The .npy files of docs/formats.md (NumPy format v1.0 written, v1/v2/v3 read). Host only.
//   rays: float32, shape (N, 8), C order: ox oy oz tmin dx dy dz tmax (= struct Ray)
//   hits: structured [('t','<f4'), ('prim','<u4'), ('u','<f4'), ('v','<f4')], shape (N,)
//   points: float32, shape (N, 3), C order (the query points of raycode query closest)
// Readers throw raycode::Error with a one-line message naming the file and the problem
// (not an npy file, unsupported version, wrong dtype or shape, Fortran order, truncated data).
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "raycode/file_io.hpp"
#include "raycode/geom/ray.hpp"

namespace raycode {

// The header dict strings raycode writes, exactly as numpy.save writes them.
inline constexpr std::string_view kRaysDescr = "'<f4'";
inline constexpr std::string_view kHitsDescr =
    "[('t', '<f4'), ('prim', '<u4'), ('u', '<f4'), ('v', '<f4')]";

// A parsed header: the descr as written in the file (whitespace kept), the order, the shape.
struct NpyHeader {
  uint8_t major = 1, minor = 0;
  std::string descr;
  bool fortran_order = false;
  std::vector<uint64_t> shape;
  uint64_t data_offset = 0;  // bytes from the file start to the first element
};

// The complete v1.0 preamble (magic, version, length, dict, padding, '\n'): numpy's layout, the
// total a multiple of 64 bytes. Throws Error if the dict does not fit a v1.0 header.
std::string npy_header_v1(std::string_view descr, bool fortran_order,
                          const std::vector<uint64_t>& shape);
// Parses the preamble of an in-memory file; `what` names it in error messages.
NpyHeader parse_npy_header(std::string_view bytes, const std::string& what);

// Writers replace the file whole (file_io.hpp's PendingFile): a failed write leaves the old one.
// Readers read only regular files, and only after the header and the file size agree.
void write_rays_npy(const std::filesystem::path& path, const std::vector<Ray>& rays);
std::vector<Ray> read_rays_npy(const std::filesystem::path& path);
void write_hits_npy(const std::filesystem::path& path, const std::vector<Hit>& hits);
std::vector<Hit> read_hits_npy(const std::filesystem::path& path);
// Query points (raycode query closest): float32, shape (N, 3), C order.
std::vector<Vec3f> read_points_npy(const std::filesystem::path& path);
// The writers' first step: the complete file under a temporary name, renamed by commit(), so
// that several outputs can all be written before any replaces its old file.
PendingFile prepare_rays_npy(const std::filesystem::path& path, const std::vector<Ray>& rays);
PendingFile prepare_hits_npy(const std::filesystem::path& path, const std::vector<Hit>& hits);

// In-memory forms of the above (the file functions call these).
std::string encode_rays_npy(const std::vector<Ray>& rays);
std::vector<Ray> decode_rays_npy(std::string_view bytes, const std::string& what);
std::string encode_hits_npy(const std::vector<Hit>& hits);
std::vector<Hit> decode_hits_npy(std::string_view bytes, const std::string& what);

}  // namespace raycode
