// An accel as bytes (a pickled raycode.Accel), read back without a rebuild.
//
// Layout (little endian): a 32-byte header, then the payload.
//   0  char[8]  magic "RCACCEL1"
//   8  uint32   version (kVersion)
//  12  uint32   flags: 1 = the load-order triangles are kept (brute), 2 = ref_tris are kept
//  16  uint64   payload bytes
//  24  uint64   checksum of the payload (the scene cache's fnv1a64)
// Payload, in order; every array is a uint64 count, then count × its element's bytes:
//   uint32 builder, uint32 triangle count, uint64 fnv1a64 of the scene's triangles;
//   TreeStats: uint32 nodes, leaves, depth, refs, max_leaf_refs; float64 sah_cost, epo,
//     build_ms; uint64 peak_bytes;
//   the tree: nodes (44 bytes each: box lo xyz, hi xyz as float32; uint32 child[2], first_ref,
//     ref_count; int32 split_axis), refs (uint32), ref_boxes (24 bytes each), uint64 peak_bytes;
//   uint32 layout count, then per layout of the table: its id (uint32 length, the bytes),
//     uint8 state (0 not made, 1 left out past its limits, 2 made), float64 build_ms; state 1:
//     the reason (uint32 length, bytes); state 2: uint32 node bytes, then the node array as
//     stored (LayoutBuild<L>::nodes).
// Layouts are found by id, not by position, so a row added to the table reads and writes
// without a change here; an id this build lacks, or a node size that differs, is an Error.
// The triangles are the scene's (its own bytes hold them once): ref_tris and brute's triangles
// are made from it on reading.
#include <fmt/format.h>

#include <bit>
#include <cstring>
#include <string>
#include <string_view>

#include "../scene/scene_detail.hpp"
#include "raycode/accel.hpp"
#include "raycode/core/error.hpp"
#include "raycode/layout/layout_table.hpp"

namespace raycode {
namespace {

static_assert(std::endian::native == std::endian::little, "the accel format is little endian");

constexpr char kMagic[8] = {'R', 'C', 'A', 'C', 'C', 'E', 'L', '1'};
constexpr uint32_t kVersion = 1;
constexpr uint32_t kHeaderBytes = 32;
constexpr uint32_t kKeepsTriangles = 1, kKeepsRefTris = 2;

enum class State : uint8_t { NotMade = 0, Unavailable = 1, Made = 2 };

struct Writer {
  std::string out;
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void raw(const void* p, size_t bytes) { out.append(static_cast<const char*>(p), bytes); }
  void text(std::string_view s) {
    put(uint32_t(s.size()));
    out += s;
  }
  template <class Vec>
  void array(const Vec& v) {
    put(uint64_t(v.size()));
    raw(v.data(), v.size() * sizeof(v[0]));
  }
};

// Every read checks that the bytes are there first: a count is compared with the bytes left
// before it is multiplied, so no count can overflow or read past the end.
struct Reader {
  std::string_view in;
  void need(uint64_t bytes, const char* what) const {
    if (bytes > in.size())
      throw Error(
          fmt::format("truncated accel data ({} needs {} bytes, {} left)", what, bytes, in.size()));
  }
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, in.data(), sizeof v);
    in.remove_prefix(sizeof v);
    return v;
  }
  std::string_view take(uint64_t bytes, const char* what) {
    need(bytes, what);
    std::string_view s = in.substr(0, size_t(bytes));
    in.remove_prefix(size_t(bytes));
    return s;
  }
  std::string text(const char* what) { return std::string(take(get<uint32_t>(what), what)); }
  // count elements of elem bytes each, count read first.
  uint64_t count(uint64_t elem, const char* what) {
    const uint64_t n = get<uint64_t>(what);
    if (n > in.size() / elem) need(UINT64_MAX, what);  // more elements than bytes left
    return n;
  }
  template <class Vec>
  void array(Vec& v, const char* what) {
    using T = std::decay_t<decltype(v[0])>;
    const uint64_t n = count(sizeof(T), what);
    v.resize(size_t(n));
    const std::string_view bytes = take(n * sizeof(T), what);
    if (n != 0) std::memcpy(v.data(), bytes.data(), bytes.size());  // data() of none may be null
  }
};

// A tree node without its padding, so that equal accels give equal bytes.
struct PackedNode {
  float lo[3], hi[3];
  uint32_t child[2], first_ref, ref_count;
  int32_t split_axis;
};
static_assert(sizeof(PackedNode) == 44);

void write_tree(Writer& w, const BinaryTree& t) {
  w.put(uint64_t(t.nodes.size()));
  for (const BinaryNode& n : t.nodes) {
    const PackedNode p{{n.box.lo.x, n.box.lo.y, n.box.lo.z},
                       {n.box.hi.x, n.box.hi.y, n.box.hi.z},
                       {n.child[0], n.child[1]},
                       n.first_ref,
                       n.ref_count,
                       n.split_axis};
    w.put(p);
  }
  w.array(t.refs);
  w.array(t.ref_boxes);
  w.put(t.peak_bytes);
}

BinaryTree read_tree(Reader& r) {
  BinaryTree t;
  t.nodes.resize(size_t(r.count(sizeof(PackedNode), "the tree's nodes")));
  for (BinaryNode& n : t.nodes) {
    const PackedNode p = r.get<PackedNode>("a tree node");
    n.box.lo = {p.lo[0], p.lo[1], p.lo[2]};
    n.box.hi = {p.hi[0], p.hi[1], p.hi[2]};
    n.child[0] = p.child[0];
    n.child[1] = p.child[1];
    n.first_ref = p.first_ref;
    n.ref_count = p.ref_count;
    n.split_axis = p.split_axis;
  }
  r.array(t.refs, "the tree's refs");
  r.array(t.ref_boxes, "the tree's ref boxes");
  t.peak_bytes = r.get<uint64_t>("the tree's peak bytes");
  return t;
}

uint64_t triangles_hash(const std::vector<Triangle>& t) {
  return detail::fnv1a64(t.data(), t.size() * sizeof(Triangle));
}

// Reads layout L's node array into stores[L].
template <Layout L>
void read_layout(Reader& r, LayoutStores& stores) {
  const uint32_t bytes = r.get<uint32_t>("a layout's node bytes");
  if (bytes != node_bytes(L))
    throw Error(fmt::format("accel data: layout {} has {}-byte nodes, this build's have {}",
                            layout_name(L), bytes, node_bytes(L)));
  r.array(stored_nodes<L>(stores[L]), "a layout's nodes");
}

// Checks layout L, when it was read, as build_layout does.
template <Layout L>
void validate_layout(const LayoutStores& stores, const LayoutInput& input) {
  const auto* stored = std::any_cast<LayoutStored<L>>(&stores[L].stored);
  if (!stored) return;
  constexpr Layout from = layout_from(L);
  if constexpr (from == Layout::None) {
    LayoutBuild<L>::validate(*stored, input);
  } else {
    const auto* made = std::any_cast<LayoutStored<from>>(&stores[from].stored);
    if (!made)
      throw Error(fmt::format("accel data: layout {} without its {} layout", layout_name(L),
                              layout_name(from)));
    LayoutBuild<L>::validate(*stored, input, *made);
  }
}

// Whether a method that traverses layout l reads the per-reference triangles (every binary
// layout's: TriangleLeaf over ref_tris; the wide ones read their leaf blocks).
bool reads_ref_tris(Layout l) {
  for (Method m : all_methods())
    if (layout_of(m) == l && m != Method::Brute && wide_width(m) == 0) return true;
  return false;
}

// The wide leaf blocks hold copies of the scene's triangles: each used lane must name a triangle
// of this scene and hold it bit for bit, or a trace would report a prim (an index the callers
// look up) and a hit of no triangle.
void check_wide_blocks(const LayoutStores& stores, const Scene& scene) {
  const auto* leaves =
      std::any_cast<LayoutStored<Layout::WideBlocks>>(&stores[Layout::WideBlocks].stored);
  if (!leaves) return;
  for (size_t b = 0; b < leaves->blocks.size(); ++b)
    for (uint32_t lane = 0; lane < 4; ++lane) {
      const uint32_t prim = leaves->blocks[b].prim[lane];
      if (prim == kWideNoPrim) continue;
      const Triangle t = leaves->blocks[b].triangle(lane);
      if (prim >= scene.triangles.size() ||
          std::memcmp(&t, &scene.triangles[prim], sizeof(Triangle)) != 0)
        throw Error(fmt::format("accel data: wide block {} lane {} is not triangle {} of the scene",
                                b, lane, prim));
    }
}

}  // namespace

std::string accel_to_bytes(const Accel& a, const Scene& scene) {
  if (scene.triangles.size() != a.triangle_count)
    throw Error(
        fmt::format("accel_to_bytes: the scene has {} triangles, the accel was built from {}",
                    scene.triangles.size(), a.triangle_count));
  Writer w;
  w.put(uint32_t(a.builder));
  w.put(a.triangle_count);
  w.put(triangles_hash(scene.triangles));
  const TreeStats& s = a.stats;
  for (uint32_t v : {s.nodes, s.leaves, s.depth, s.refs, s.max_leaf_refs}) w.put(v);
  for (double v : {s.sah_cost, s.epo, s.build_ms}) w.put(v);
  w.put(s.peak_bytes);
  write_tree(w, a.tree);
  w.put(uint32_t(kLayoutCount - 1));
  for_each_layout([&](auto tag) {
    constexpr Layout L = decltype(tag)::value;
    const LayoutStore& st = a.layouts[L];
    w.text(layout_name(L));
    const State state = !st.unavailable.empty() ? State::Unavailable
                        : st.stored.has_value() ? State::Made
                                                : State::NotMade;
    w.put(state);
    w.put(st.build_ms);
    if (state == State::Unavailable) w.text(st.unavailable);
    if (state == State::Made) {
      w.put(node_bytes(L));
      w.array(a.nodes<L>());
    }
  });
  uint32_t flags = 0;
  if (a.triangle_count > 0 && a.triangles.size() == a.triangle_count) flags |= kKeepsTriangles;
  if (!a.ref_tris.empty()) flags |= kKeepsRefTris;
  return std::string(kMagic, 8) + std::string(reinterpret_cast<const char*>(&kVersion), 4) +
         std::string(reinterpret_cast<const char*>(&flags), 4) +
         [&] {
           std::string tail(16, '\0');
           const uint64_t n = w.out.size(), h = detail::fnv1a64(w.out.data(), w.out.size());
           std::memcpy(tail.data(), &n, 8);
           std::memcpy(tail.data() + 8, &h, 8);
           return tail;
         }() +
         w.out;
}

Accel accel_from_bytes(std::string_view bytes, const Scene& scene) {
  if (bytes.size() < kHeaderBytes) throw Error("truncated accel data (no complete header)");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0) throw Error("not raycode accel data (bad magic)");
  uint32_t version, flags;
  uint64_t payload, checksum;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&flags, bytes.data() + 12, 4);
  std::memcpy(&payload, bytes.data() + 16, 8);
  std::memcpy(&checksum, bytes.data() + 24, 8);
  if (version != kVersion)
    throw Error(fmt::format("unsupported accel data version {} (this raycode reads {})", version,
                            kVersion));
  if (payload != bytes.size() - kHeaderBytes)
    throw Error(fmt::format("truncated or oversized accel data ({} payload bytes, found {})",
                            payload, bytes.size() - kHeaderBytes));
  Reader r{bytes.substr(kHeaderBytes)};
  if (detail::fnv1a64(r.in.data(), r.in.size()) != checksum)
    throw Error("corrupted accel data (checksum mismatch)");
  Accel a;
  const uint32_t builder = r.get<uint32_t>("the builder");
  if (builder > uint32_t(Builder::Sbvh)) throw Error("accel data: unknown builder");
  a.builder = Builder(builder);
  a.triangle_count = r.get<uint32_t>("the triangle count");
  const uint64_t hash = r.get<uint64_t>("the scene hash");
  if (scene.triangles.size() != a.triangle_count || triangles_hash(scene.triangles) != hash)
    throw Error(fmt::format("accel data of another scene ({} triangles; this scene has {}{})",
                            a.triangle_count, scene.triangles.size(),
                            scene.triangles.size() == a.triangle_count ? ", other ones" : ""));
  TreeStats& s = a.stats;
  for (uint32_t* v : {&s.nodes, &s.leaves, &s.depth, &s.refs, &s.max_leaf_refs})
    *v = r.get<uint32_t>("the tree statistics");
  for (double* v : {&s.sah_cost, &s.epo, &s.build_ms}) *v = r.get<double>("the tree statistics");
  s.peak_bytes = r.get<uint64_t>("the tree statistics");
  a.tree = read_tree(r);
  validate(a.tree, a.triangle_count);  // refs are triangle indices, ranges inside refs, ...
  if (s.depth > kMaxDepth) throw Error("accel data: tree statistics past the depth limit");
  if (flags & kKeepsTriangles) a.triangles = scene.triangles;
  const uint32_t layouts = r.get<uint32_t>("the layout count");
  if (layouts > r.in.size()) r.need(UINT64_MAX, "the layouts");
  for (uint32_t i = 0; i < layouts; ++i) {
    const std::string id = r.text("a layout id");
    const State state = r.get<State>("a layout state");
    const double ms = r.get<double>("a layout's build time");
    bool known = false;
    for_each_layout([&](auto tag) {
      constexpr Layout L = decltype(tag)::value;
      if (id != layout_name(L)) return;
      known = true;
      LayoutStore& st = a.layouts[L];
      if (st.stored.has_value() || !st.unavailable.empty())
        throw Error(fmt::format("accel data: layout {} twice", id));
      st.build_ms = ms;
      if (state == State::Unavailable)
        st.unavailable = r.text("a layout's reason");
      else if (state == State::Made)
        read_layout<L>(r, a.layouts);
      else if (state != State::NotMade)
        throw Error("accel data: unknown layout state");
      if (state == State::Unavailable && st.unavailable.empty())
        throw Error("accel data: a layout left out without a reason");
    });
    if (!known) throw Error(fmt::format("accel data: layout '{}' is not one this raycode has", id));
  }
  if (!r.in.empty()) throw Error("accel data: bytes after the layouts");
  // ref_tris are made again from the scene where the accel kept them, and wherever a layout
  // read needs them, whatever the flags say: no method reads triangles that are not there.
  bool ref_tris = flags & kKeepsRefTris;
  for (uint32_t l = 1; l < kLayoutCount; ++l)
    ref_tris = ref_tris || (a.layouts.of[l].stored.has_value() && reads_ref_tris(Layout(l)));
  if (ref_tris) {
    a.ref_prims = a.tree.refs;
    a.ref_tris.reserve(a.tree.refs.size());
    for (uint32_t ref : a.tree.refs) a.ref_tris.push_back(scene.triangles[ref]);
  }
  const LayoutInput input{a.tree, a.ref_tris, a.ref_prims, uint32_t(a.tree.refs.size())};
  for_each_layout([&](auto tag) { validate_layout<decltype(tag)::value>(a.layouts, input); });
  check_wide_blocks(a.layouts, scene);
  return a;
}

}  // namespace raycode
