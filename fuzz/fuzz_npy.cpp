// The .npy readers (include/raycode/npy.hpp) on arbitrary bytes: every input is a value or a
// raycode::Error, the in-memory decoder and the file reader agree, and what decodes encodes back
// to a file that decodes to the same elements.
#include <cstring>
#include <optional>
#include <vector>

#include "fuzz_support.hpp"
#include "raycode/core/error.hpp"
#include "raycode/npy.hpp"

namespace {

using namespace raycode;

template <class F>
auto value_or_error(F&& f) -> std::optional<decltype(f())> {
  try {
    return f();
  } catch (const Error&) {
    return std::nullopt;
  }
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

template <class T, class Decode, class Read, class Encode>
void check_reader(std::string_view bytes, const std::filesystem::path& path, const char* kind,
                  Decode decode, Read read, Encode encode) {
  const auto mem = value_or_error([&] { return decode(bytes, std::string("fuzz input")); });
  const auto file = value_or_error([&] { return read(path); });
  if (mem.has_value() != file.has_value())
    fuzz::fail(fmt::format("{}: decode_{}_npy {} but read_{}_npy {}", kind, kind,
                           mem ? "succeeds" : "throws", kind, file ? "succeeds" : "throws"));
  if (!mem) return;
  if (!same_bits(*mem, *file))
    fuzz::fail(fmt::format("{}: the decoder and the file reader differ", kind));
  const std::vector<T> again = decode(encode(*mem), std::string("re-encoded"));
  if (!same_bits(*mem, again))
    fuzz::fail(fmt::format("{}: encode then decode changes the elements", kind));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes = fuzz::as_text(data, size);
  if (const auto h = value_or_error([&] { return parse_npy_header(bytes, "fuzz input"); }))
    if (h->data_offset > bytes.size()) fuzz::fail("the header ends past the input");
  const std::filesystem::path path = fuzz::scratch_file("in.npy", bytes);
  check_reader<Ray>(bytes, path, "rays", decode_rays_npy, read_rays_npy, encode_rays_npy);
  check_reader<Hit>(bytes, path, "hits", decode_hits_npy, read_hits_npy, encode_hits_npy);
  return 0;
}
