// The renderer: heat values and maps (colour map ends, the colour bar), the shaded image against
// the brute-force hits, ambient occlusion, and PNG files read back with stb_image.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <limits>

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb_image.h>

#include "../src/render/colour_map.hpp"  // white box: the map's ends
#include "raycode/core/error.hpp"
#include "raycode/image.hpp"
#include "raycode/raygen.hpp"
#include "raycode/render.hpp"
#include "raycode/trace.hpp"
#include "support.hpp"

using namespace raycode;
namespace fs = std::filesystem;

namespace {

using detail::colour_map;
using detail::Rgb8;

Rgb8 pixel(const Image& img, uint32_t x, uint32_t y) {
  const uint8_t* p = &img.rgb[(size_t(y) * img.width + x) * 3];
  return {p[0], p[1], p[2]};
}

int brightness(Rgb8 c) {
  return int(c[0]) + int(c[1]) + int(c[2]);
}

// One triangle in the plane z = 2, seen from the origin along +z.
Scene one_triangle() {
  Scene s;
  s.name = "one-triangle";
  s.triangles = {{{-1.f, -1.f, 2.f}, {1.f, -1.f, 2.f}, {0.f, 1.f, 2.f}}};
  return s;
}

const Camera kFrontCamera{{0.f, 0.f, 0.f}, {0.f, 0.f, 1.f}, {0.f, 1.f, 0.f}, 90.f};

// A floor (y = 0) meeting a wall (z = 3) in a corner.
Scene corner() {
  Scene s;
  s.name = "corner";
  s.triangles = {
      {{-10.f, 0.f, -10.f}, {10.f, 0.f, -10.f}, {10.f, 0.f, 10.f}},  // floor
      {{-10.f, 0.f, -10.f}, {10.f, 0.f, 10.f}, {-10.f, 0.f, 10.f}},
      {{-10.f, 0.f, 3.f}, {10.f, 0.f, 3.f}, {10.f, 10.f, 3.f}},  // wall
      {{-10.f, 0.f, 3.f}, {10.f, 10.f, 3.f}, {-10.f, 10.f, 3.f}},
  };
  return s;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST(Render, HeatQuantities) {
  const RayCounters c{.node_visits = 7, .box_tests = 11, .tri_tests = 3, .parent_steps = 5};
  EXPECT_EQ(heat_value(c, HeatQuantity::BoxTests), 11u);
  EXPECT_EQ(heat_value(c, HeatQuantity::NodeVisits), 7u);
  EXPECT_EQ(heat_value(c, HeatQuantity::TriTests), 3u);
  for (HeatQuantity q : {HeatQuantity::BoxTests, HeatQuantity::NodeVisits, HeatQuantity::TriTests})
    EXPECT_EQ(parse_heat_quantity(heat_quantity_id(q)), q);
  EXPECT_EQ(heat_quantity_id(HeatQuantity::NodeVisits), "node_visits");
  try {
    parse_heat_quantity("parent_steps");
    ADD_FAILURE() << "no Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("box_tests, node_visits, tri_tests"), std::string::npos)
        << e.what();
  }
}

TEST(Render, HeatScaleMax) {
  std::vector<uint32_t> v(100);
  for (uint32_t i = 0; i < 100; ++i) v[i] = i + 1;  // 1..100: the 99th of 100 is 99
  EXPECT_EQ(heat_scale_max(v), 99.f);
  EXPECT_EQ(heat_scale_max(std::vector<uint32_t>(10, 0)), 1.f);  // at least 1
  EXPECT_EQ(heat_scale_max({}), 1.f);
}

TEST(Render, HeatMapEndsAndColourBar) {
  const uint32_t w = 6, h = 240;
  const float scale = 10.f;
  std::vector<uint32_t> values(size_t(w) * h);
  const uint32_t row[w] = {0, 5, 10, 11, 1000, std::numeric_limits<uint32_t>::max()};
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) values[size_t(y) * w + x] = row[x];
  const std::string label = "box tests / ray";
  const Image img = render_heat_map(values, w, h, scale, label);
  const uint32_t bar = heat_bar_width(h, label);
  EXPECT_GT(bar, 0u);
  EXPECT_EQ(img.width, w + bar);
  EXPECT_EQ(img.height, h);
  ASSERT_EQ(img.rgb.size(), size_t(img.width) * img.height * 3);
  const Rgb8 lo = colour_map(0.f), hi = colour_map(1.f);
  ASSERT_NE(lo, hi);
  for (uint32_t y = 0; y < h; y += 37) {
    EXPECT_EQ(pixel(img, 0, y), lo);
    for (uint32_t x = 2; x < w; ++x) EXPECT_EQ(pixel(img, x, y), hi) << "value " << row[x];
    EXPECT_NE(pixel(img, 1, y), lo);
    EXPECT_NE(pixel(img, 1, y), hi);
  }
  // The bar holds the whole gradient (both ends), ink and paper.
  bool has_lo = false, has_hi = false, has_ink = false, has_paper = false;
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = w; x < img.width; ++x) {
      const Rgb8 c = pixel(img, x, y);
      has_lo |= c == lo, has_hi |= c == hi;
      has_ink |= c == Rgb8{0, 0, 0}, has_paper |= c == Rgb8{255, 255, 255};
    }
  EXPECT_TRUE(has_lo && has_hi && has_ink && has_paper);
  // The bar's width depends on the height and the label, not on the scale.
  EXPECT_EQ(render_heat_map(values, w, h, 12345.f, label).width, img.width);
  EXPECT_GT(heat_bar_width(h, std::string(60, 'x')), bar);
}

TEST(Render, HeatMapOfAnySizeAndLabel) {
  // Too small for the bar's gradient and text, and a label with bytes the font lacks: clipped,
  // never out of bounds (ASan builds would catch a stray write).
  for (uint32_t h : {1u, 2u, 9u, 30u, 2000u}) {
    const std::vector<uint32_t> values(h, 3);
    const Image img = render_heat_map(values, 1, h, 4.f, "\xff\n\t ray/s \x80");
    EXPECT_EQ(img.width, 1 + heat_bar_width(h, "\xff\n\t ray/s \x80"));
    EXPECT_EQ(img.rgb.size(), size_t(img.width) * h * 3);
  }
  const std::vector<uint32_t> four(4, 1);
  EXPECT_THROW(render_heat_map(four, 3, 1, 1.f, "x"), Error);  // 4 values for 3 pixels
  EXPECT_THROW(render_heat_map(four, 0, 0, 1.f, "x"), Error);
  EXPECT_THROW(render_heat_map(four, 2, 2, 0.f, "x"), Error);
  EXPECT_THROW(render_heat_map(four, 2, 2, std::numeric_limits<float>::quiet_NaN(), "x"), Error);
  EXPECT_THROW(render_heat_map(four, 2, 2, std::numeric_limits<float>::infinity(), "x"), Error);
}

TEST(Render, ShadedHitsAndMissesFollowTheBruteHits) {
  const Scene scene = one_triangle();
  const Accel accel = build_accel(scene, Builder::Sah);
  const uint32_t w = 40, h = 30;
  const std::vector<Ray> rays = primary_rays(kFrontCamera, w, h);
  const std::vector<Hit> brute = test::brute_hits(accel, rays);
  size_t hit_count = 0;
  for (const Hit& hit : brute) hit_count += hit.is_hit();
  ASSERT_GT(hit_count, 0u);
  ASSERT_LT(hit_count, rays.size());
  for (Method m : {Method::StackDist, Method::RaycodeGeo, Method::Brute})
    for (uint32_t ao : {0u, 8u}) {
      const Image img =
          render_shaded(scene, accel, kFrontCamera, w, h, {.method = m, .ao_samples = ao});
      ASSERT_EQ(img.width, w);
      ASSERT_EQ(img.height, h);
      ASSERT_EQ(img.rgb.size(), size_t(w) * h * 3);
      std::optional<Rgb8> background;
      for (size_t i = 0; i < brute.size(); ++i)
        if (!brute[i].is_hit()) {
          const Rgb8 c = pixel(img, uint32_t(i % w), uint32_t(i / w));
          if (!background) background = c;
          EXPECT_EQ(c, *background) << method_id(m) << " pixel " << i;
        }
      for (size_t i = 0; i < brute.size(); ++i) {
        if (brute[i].is_hit()) {
          EXPECT_NE(pixel(img, uint32_t(i % w), uint32_t(i / w)), *background)
              << method_id(m) << " pixel " << i;
        }
      }
    }
}

TEST(Render, ShadedIsTheSameAtAnyThreadCount) {
  const Scene scene = make_procedural_scene("atrium");
  const Accel accel =
      build_accel(scene, Builder::Sah, {.methods = {Method::StackDist, Method::RaycodeGeo}});
  const Camera cam = default_camera(scene.bounds());
  const Image one = render_shaded(scene, accel, cam, 48, 36, {.ao_samples = 4, .threads = 1});
  const Image all = render_shaded(scene, accel, cam, 48, 36, {.ao_samples = 4, .threads = 0});
  EXPECT_EQ(one.rgb, all.rgb);
  // Another method finds the same hits, so the same image.
  const Image geo =
      render_shaded(scene, accel, cam, 48, 36, {.method = Method::RaycodeGeo, .ao_samples = 4});
  EXPECT_EQ(geo.rgb, one.rgb);
}

TEST(Render, AmbientOcclusionDarkensTheCorner) {
  const Scene scene = corner();
  const Accel accel = build_accel(scene, Builder::Sah);
  const Camera cam{{0.f, 4.f, -6.f}, {0.f, 0.f, 3.f}, {0.f, 1.f, 0.f}, 65.f};
  const uint32_t w = 64, h = 48;
  const float ao_distance = 1.f;
  const std::vector<Ray> rays = primary_rays(cam, w, h);
  const std::vector<Hit> hits = test::brute_hits(accel, rays);
  // The floor pixel nearest the wall (within half of ao_distance), and one more than ao_distance
  // away from it.
  std::optional<size_t> near, open;
  float near_z = 2.5f;
  for (size_t i = 0; i < rays.size(); ++i) {
    if (!hits[i].is_hit() || hits[i].prim > 1) continue;
    const float z = rays[i].org.z + rays[i].dir.z * hits[i].t;
    if (z > near_z && z < 2.99f) near = i, near_z = z;
    if (!open && z < 1.5f && z > 0.f) open = i;
  }
  ASSERT_TRUE(near && open);
  const ShadeOptions plain{.ao_samples = 0};
  const ShadeOptions ao{.ao_samples = 64, .ao_distance = ao_distance};
  const Image without = render_shaded(scene, accel, cam, w, h, plain);
  const Image with = render_shaded(scene, accel, cam, w, h, ao);
  auto at = [&](const Image& img, size_t i) {
    return pixel(img, uint32_t(i % w), uint32_t(i / w));
  };
  // Nothing within ao_distance of the open pixel: AO leaves it as it was.
  EXPECT_EQ(at(with, *open), at(without, *open));
  // The wall hides part of the corner pixel's hemisphere.
  EXPECT_LT(brightness(at(with, *near)), brightness(at(without, *near)));
  EXPECT_LT(brightness(at(with, *near)) * 1000 / brightness(at(without, *near)),
            brightness(at(with, *open)) * 1000 / brightness(at(without, *open)));
}

TEST(Render, ShadedRejectsBadInput) {
  const Scene scene = one_triangle();
  const Accel accel = build_accel(scene, Builder::Sah);
  EXPECT_THROW(render_shaded(scene, accel, kFrontCamera, 0, 10), Error);
  EXPECT_THROW(render_shaded(scene, accel, kFrontCamera, 65536, 65536), Error);  // > 2^31 rays
  EXPECT_THROW(render_shaded(scene, accel, kFrontCamera, 4, 4, {.ao_distance = -1.f}), Error);
  EXPECT_THROW(render_shaded(scene, accel, kFrontCamera, 4, 4,
                             {.ao_distance = std::numeric_limits<float>::infinity()}),
               Error);
  Camera bad = kFrontCamera;
  bad.at = bad.eye;
  EXPECT_THROW(render_shaded(scene, accel, bad, 4, 4), Error);
  const Scene other = corner();
  EXPECT_THROW(render_shaded(other, accel, kFrontCamera, 4, 4), Error);  // not this scene's accel
  const Accel no_skip = build_accel(scene, Builder::Sah, {.methods = {Method::StackDist}});
  EXPECT_THROW(render_shaded(scene, no_skip, kFrontCamera, 4, 4, {.method = Method::SkipFixed}),
               Error);
}

TEST(Render, PngRoundTrip) {
  const fs::path dir = test::temp_dir("render_png");
  Image img;
  img.width = 7;
  img.height = 5;
  img.rgb.resize(7 * 5 * 3);
  for (size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = uint8_t(i * 37 + (i >> 3));
  const fs::path path = dir / "roundtrip.png";
  write_png(path.string(), img);
  const std::string bytes = slurp(path);
  ASSERT_GE(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  int w = 0, h = 0, n = 0;
  stbi_uc* back = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()),
                                        int(bytes.size()), &w, &h, &n, 3);
  ASSERT_NE(back, nullptr) << stbi_failure_reason();
  EXPECT_EQ(w, 7);
  EXPECT_EQ(h, 5);
  EXPECT_EQ(n, 3);
  EXPECT_EQ(std::vector<uint8_t>(back, back + img.rgb.size()), img.rgb);
  stbi_image_free(back);
  // Written whole: nothing but the file in the folder.
  size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1u);
}

TEST(Render, PngErrors) {
  const fs::path dir = test::temp_dir("render_png_errors");
  Image img;
  img.width = 2;
  img.height = 2;
  img.rgb.assign(12, 128);
  const fs::path missing = dir / "absent" / "x.png";
  try {
    write_png(missing.string(), img);
    ADD_FAILURE() << "no Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "absent"));
  Image short_data = img;
  short_data.rgb.resize(11);
  EXPECT_THROW(write_png((dir / "short.png").string(), short_data), Error);
  Image empty;
  EXPECT_THROW(write_png((dir / "empty.png").string(), empty), Error);
  EXPECT_TRUE(fs::is_empty(dir));
  EXPECT_THROW(check_png_size(0, 10), Error);
  EXPECT_THROW(check_png_size(100000, 100000), Error);
  EXPECT_NO_THROW(check_png_size(1920, 1080));
}
