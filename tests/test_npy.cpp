// The .npy reader and writer: round trips, numpy's exact header layout, and rejections.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "raycode/core/error.hpp"
#include "raycode/npy.hpp"
#include "support.hpp"

using namespace raycode;

namespace {

// A header of format version `major` with the given dict, padded like numpy (total % 64 == 0).
std::string make_header(int major, const std::string& dict) {
  const size_t len_bytes = major == 1 ? 2 : 4;
  const size_t prefix = 8 + len_bytes;
  std::string d = dict;
  while ((prefix + d.size() + 1) % 64 != 0) d += ' ';
  d += '\n';
  std::string h = "\x93NUMPY";
  h += char(major);
  h += char(0);
  for (size_t k = 0; k < len_bytes; ++k) h += char((d.size() >> (8 * k)) & 0xFF);
  return h + d;
}

std::vector<Ray> sample_rays() {
  return {{{1.f, -2.f, 3.5f}, 0.f, {0.f, -0.f, 1.f}, INFINITY},
          {{-1e30f, 1e-30f, 0.f}, 0.25f, {1.f, 2.f, 3.f}, 7.f},
          {{0.1f, 0.2f, 0.3f}, 1e-5f, {-1.f, 0.f, 0.f}, 1.f}};
}

template <class T>
std::string raw(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

void expect_one_line_error(const std::string& bytes, bool rays, const std::string& word) {
  try {
    if (rays) decode_rays_npy(bytes, "x.npy");
    else decode_hits_npy(bytes, "x.npy");
    ADD_FAILURE() << "accepted a bad file; expected an error about '" << word << "'";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_NE(m.find(word), std::string::npos) << m;
    EXPECT_NE(m.find("x.npy"), std::string::npos) << m;
  }
}

}  // namespace

TEST(Npy, RaysRoundTripBitExact) {
  const std::vector<Ray> rays = sample_rays();
  const std::vector<Ray> back = decode_rays_npy(encode_rays_npy(rays), "mem");
  ASSERT_EQ(back.size(), rays.size());
  EXPECT_EQ(raw(back), raw(rays));  // bit for bit, -0 and inf included
  EXPECT_TRUE(decode_rays_npy(encode_rays_npy({}), "mem").empty());
}

TEST(Npy, HitsRoundTripThroughFiles) {
  const std::vector<Hit> hits = {{1.5f, 7u, 0.25f, 0.5f}, Hit{}, {0.f, 0u, 1.f, 0.f}};
  const auto dir = test::temp_dir("npy_hits");
  write_hits_npy(dir / "h.npy", hits);
  const std::vector<Hit> back = read_hits_npy(dir / "h.npy");
  EXPECT_EQ(raw(back), raw(hits));
  EXPECT_TRUE(std::isinf(back[1].t));
  EXPECT_EQ(back[1].prim, kInvalidPrim);
  write_rays_npy(dir / "r.npy", sample_rays());
  EXPECT_EQ(raw(read_rays_npy(dir / "r.npy")), raw(sample_rays()));
}

TEST(Npy, HeaderLayoutIsNumpys) {
  for (size_t n : {size_t(0), size_t(3), size_t(123456789)}) {
    const std::string h = npy_header_v1(kHitsDescr, false, {n});
    ASSERT_EQ(h.size() % 64, 0u);
    EXPECT_EQ(h.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
    const size_t len = uint8_t(h[8]) | (size_t(uint8_t(h[9])) << 8);
    EXPECT_EQ(len + 10, h.size());
    EXPECT_EQ(h.back(), '\n');
    const std::string dict = "{'descr': [('t', '<f4'), ('prim', '<u4'), ('u', '<f4'), ('v', '<f4')], "
                             "'fortran_order': False, 'shape': (" + std::to_string(n) + ",), }";
    EXPECT_EQ(h.substr(10, dict.size()), dict);
    EXPECT_EQ(h.find_first_not_of(' ', 10 + dict.size()), h.size() - 1);  // only spaces, then '\n'
  }
  const std::string r = encode_rays_npy(sample_rays());
  const std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 8), }";
  EXPECT_EQ(r.substr(10, dict.size()), dict);
  EXPECT_EQ((r.size() - 3 * sizeof(Ray)) % 64, 0u);
  const NpyHeader ph = parse_npy_header(r, "mem");
  EXPECT_EQ(ph.data_offset % 64, 0u);
  EXPECT_EQ(ph.shape, (std::vector<uint64_t>{3, 8}));
}

TEST(Npy, ReadsVersions2And3AndOtherKeyOrders) {
  const std::vector<Ray> rays = sample_rays();
  for (int major : {1, 2, 3}) {
    const std::string h = make_header(major, "{'shape': (3,8), 'fortran_order': False, \"descr\": '<f4'}");
    EXPECT_EQ(raw(decode_rays_npy(h + raw(rays), "v")), raw(rays)) << "version " << major;
  }
  const std::vector<Hit> hits = {{2.f, 1u, 0.f, 0.f}};
  const std::string h = make_header(2, "{'descr': [('t','<f4'),('prim','<u4'),('u','<f4'),('v','<f4')], "
                                       "'fortran_order': False, 'shape': (1,)}");
  EXPECT_EQ(raw(decode_hits_npy(h + raw(hits), "v")), raw(hits));
}

TEST(Npy, RejectsBadFiles) {
  const std::string data = raw(sample_rays());
  auto rays_with = [&](const std::string& dict) { return make_header(1, dict) + data; };
  expect_one_line_error(rays_with("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }"), true, "dtype");
  expect_one_line_error(rays_with("{'descr': '<i4', 'fortran_order': False, 'shape': (3, 8), }"), true, "dtype");
  expect_one_line_error(rays_with("{'descr': '>f4', 'fortran_order': False, 'shape': (3, 8), }"), true, "dtype");
  expect_one_line_error(rays_with("{'descr': '<f4', 'fortran_order': False, 'shape': (4, 6), }"), true, "shape");
  expect_one_line_error(rays_with("{'descr': '<f4', 'fortran_order': False, 'shape': (24,), }"), true, "shape");
  expect_one_line_error(rays_with("{'descr': '<f4', 'fortran_order': True, 'shape': (3, 8), }"), true, "Fortran");
  expect_one_line_error(rays_with("{'descr': '<f4', 'fortran_order': False, 'shape': (4, 8), }"), true, "truncated");
  expect_one_line_error(rays_with("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 8), }"), true, "bytes after");
  expect_one_line_error(rays_with("{'descr': '<f4', 'shape': (3, 8), }"), true, "lacks");
  expect_one_line_error(rays_with("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 8)"), true, "malformed");
  const std::string good = encode_rays_npy(sample_rays());
  expect_one_line_error(good.substr(0, good.size() - 1), true, "truncated");
  expect_one_line_error(good.substr(0, 40), true, "truncated");
  expect_one_line_error("", true, "not an npy");
  expect_one_line_error("hello, world: certainly not numpy\n", true, "not an npy");
  std::string v9 = good;
  v9[6] = 9;
  expect_one_line_error(v9, true, "version");
  // A rays file is not a hits file and the other way round.
  expect_one_line_error(good, false, "dtype");
  expect_one_line_error(encode_hits_npy({Hit{}, Hit{}}), true, "dtype");
  expect_one_line_error(make_header(1, "{'descr': [('t', '<f4'), ('prim', '<i4'), ('u', '<f4'), ('v', '<f4')], "
                                       "'fortran_order': False, 'shape': (2,), }") + std::string(32, '\0'),
                        false, "dtype");
  EXPECT_THROW(read_rays_npy(test::temp_dir("npy_missing") / "absent.npy"), Error);
}

TEST(Npy, DeeplyNestedHeaderIsAnErrorNotAStackOverflow) {
  // Legal Python literal syntax, nested far beyond any real header.
  const std::string deep = std::string(26000, '[') + std::string(26000, ']');
  const std::string bytes = make_header(1, "{'descr': " + deep + ", 'fortran_order': False, 'shape': (3, 8), }");
  expect_one_line_error(bytes + raw(sample_rays()), true, "nested");
  // Real structured dtypes nest a few levels and still parse.
  EXPECT_EQ(decode_hits_npy(encode_hits_npy({Hit{}}), "x").size(), 1u);
}

TEST(Npy, FileReaderChecksTheFileBeforeReadingIt) {
  const std::filesystem::path dir = test::temp_dir("npy_files");
  auto message = [](const std::filesystem::path& p) {
    try {
      read_rays_npy(p);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // Not a regular file: nothing is read (reading /dev/zero would never end).
  EXPECT_NE(message("/dev/zero").find("not a regular file"), std::string::npos) << message("/dev/zero");
  // A symlink loop is named as such.
  std::filesystem::create_symlink(dir / "b.npy", dir / "a.npy");
  std::filesystem::create_symlink(dir / "a.npy", dir / "b.npy");
  EXPECT_NE(message(dir / "a.npy").find("symbolic link loop"), std::string::npos) << message(dir / "a.npy");
  // Bytes beyond the data are counted from the file size: a sparse 5 GiB file, not read.
  const std::filesystem::path big = dir / "big.npy";
  write_rays_npy(big, sample_rays());
  const uint64_t size = std::filesystem::file_size(big);
  std::filesystem::resize_file(big, uint64_t(5) << 30);
  EXPECT_NE(message(big).find(std::to_string((uint64_t(5) << 30) - size) + " bytes after the data"),
            std::string::npos) << message(big);
  // A header promising more elements than the file holds: truncated, before any allocation.
  {
    std::ofstream(dir / "huge.npy", std::ios::binary)
        << make_header(1, "{'descr': '<f4', 'fortran_order': False, 'shape': (1099511627776, 8), }")
        << raw(sample_rays());
  }
  EXPECT_NE(message(dir / "huge.npy").find("truncated"), std::string::npos) << message(dir / "huge.npy");
  // The file reader gives what the in-memory one does.
  write_rays_npy(big, sample_rays());
  EXPECT_EQ(raw(read_rays_npy(big)), raw(sample_rays()));
  std::ofstream(dir / "cut.npy", std::ios::binary) << encode_rays_npy(sample_rays()).substr(0, 40);
  EXPECT_NE(message(dir / "cut.npy").find("truncated"), std::string::npos) << message(dir / "cut.npy");
  std::ofstream(dir / "empty.npy", std::ios::binary) << "";
  EXPECT_NE(message(dir / "empty.npy").find("not an npy"), std::string::npos) << message(dir / "empty.npy");
}

TEST(Npy, WritersReplaceTheFileWhole) {
  const std::filesystem::path dir = test::temp_dir("npy_atomic");
  const std::filesystem::path p = dir / "r.npy";
  write_rays_npy(p, sample_rays());
  {
    // Written but not committed: the old file stays, and the temporary one goes.
    PendingFile f = prepare_rays_npy(p, {});
    EXPECT_EQ(raw(read_rays_npy(p)), raw(sample_rays()));
  }
  EXPECT_EQ(raw(read_rays_npy(p)), raw(sample_rays()));
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);
  prepare_rays_npy(p, {}).commit();
  EXPECT_TRUE(read_rays_npy(p).empty());
}
