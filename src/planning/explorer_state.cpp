#include "topex/planning/explorer_state.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <istream>
#include <ostream>
#include <sstream>
#include <string_view>
#include <utility>

namespace topex {

// Integers and reals are written little-endian; the map's cells are OctoMap's host-order
// floats, hence the whole format assumes a little-endian host (every target topex has).
static_assert(std::endian::native == std::endian::little, "the checkpoint format is little-endian");

namespace {

constexpr char kMagic[8] = {'T', 'P', 'X', 'S', 'T', 'A', 'T', 'E'};
constexpr std::size_t kHeaderBytes = 32;  // magic, version, header size, payload size, CRC, 0

constexpr std::array<std::uint32_t, 256> makeCrcTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = makeCrcTable();

// The payload as it is built: sections of a four-letter tag and a length, then their fields.
class Writer {
 public:
  void begin(const char (&tag)[5]) {
    buf_.append(tag, 4);
    section_ = buf_.size();
    u64(0);  // the length, patched by end()
  }
  void end() {
    const std::uint64_t length = buf_.size() - section_ - 8;
    std::memcpy(buf_.data() + section_, &length, sizeof length);
  }
  void u8(std::uint8_t v) { buf_.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v) { raw(&v, sizeof v); }
  void i32(std::int32_t v) { raw(&v, sizeof v); }
  void u64(std::uint64_t v) { raw(&v, sizeof v); }
  void i64(std::int64_t v) { raw(&v, sizeof v); }
  void f64(double v) { raw(&v, sizeof v); }
  void vec(const Eigen::Vector3d& v) {
    f64(v.x());
    f64(v.y());
    f64(v.z());
  }
  void count(std::size_t n) { u32(static_cast<std::uint32_t>(n)); }
  void points(const std::vector<Eigen::Vector3d>& ps) {
    count(ps.size());
    for (const Eigen::Vector3d& p : ps) vec(p);
  }
  void str(const std::string& s) {
    count(s.size());
    buf_.append(s);
  }
  void raw(const void* data, std::size_t n) { buf_.append(static_cast<const char*>(data), n); }
  std::string& buffer() { return buf_; }

 private:
  std::string buf_;
  std::size_t section_ = 0;
};

// Reads the payload back; every read is bounds-checked, and every failure names the section.
class Reader {
 public:
  explicit Reader(std::string_view payload) : data_(payload) {}

  void begin(const char (&tag)[5]) {
    section_ = "payload";
    end_ = 0;
    if (data_.size() - pos_ < 12) fail("section '" + std::string(tag) + "' missing");
    const std::string_view found = data_.substr(pos_, 4);
    if (found != std::string_view(tag, 4)) {
      fail("expected section '" + std::string(tag) + "', found '" + printable(found) + "'");
    }
    pos_ += 4;
    const std::uint64_t length = u64();
    section_ = std::string("section '") + tag + "'";
    if (length > data_.size() - pos_) fail("longer than the payload");
    end_ = pos_ + static_cast<std::size_t>(length);
  }
  void end() {
    if (pos_ != end_) fail(std::to_string(end_ - pos_) + " bytes left over");
  }
  bool atEnd() const { return pos_ == data_.size(); }

  std::uint8_t u8() { return take<std::uint8_t>(); }
  std::uint32_t u32() { return take<std::uint32_t>(); }
  std::int32_t i32() { return take<std::int32_t>(); }
  std::uint64_t u64() { return take<std::uint64_t>(); }
  std::int64_t i64() { return take<std::int64_t>(); }
  double f64() {
    const double v = take<double>();
    if (!std::isfinite(v)) fail("a number that is not finite");
    return v;
  }
  Eigen::Vector3d vec() {
    const double x = f64(), y = f64(), z = f64();
    return {x, y, z};
  }
  bool flag() {
    const std::uint8_t v = u8();
    if (v > 1) fail("a flag that is neither 0 nor 1");
    return v == 1;
  }
  // A count of elements of at least `element_bytes` each: never more than the section holds,
  // so a corrupt count cannot make us allocate without bound.
  std::size_t count(std::size_t element_bytes) {
    const std::uint32_t n = u32();
    if (element_bytes > 0 && n > (limit() - pos_) / element_bytes) {
      fail("a count of " + std::to_string(n) + " larger than the section");
    }
    return n;
  }
  std::vector<Eigen::Vector3d> points() {
    std::vector<Eigen::Vector3d> out(count(24));
    for (Eigen::Vector3d& p : out) p = vec();
    return out;
  }
  std::string str() {
    const std::size_t n = count(1);
    std::string s(data_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  std::string_view bytes(std::size_t n) {
    need(n);
    const std::string_view out = data_.substr(pos_, n);
    pos_ += n;
    return out;
  }
  std::size_t remaining() const { return limit() - pos_; }

  [[noreturn]] void fail(const std::string& why) const {
    throw StateError("corrupt checkpoint: " + section_ + ": " + why);
  }

 private:
  std::size_t limit() const { return end_ > 0 ? end_ : data_.size(); }
  void need(std::size_t n) const {
    if (n > limit() - pos_) fail("ends early");
  }
  template <class T>
  T take() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  static std::string printable(std::string_view s) {
    std::string out;
    for (char c : s) out += (c >= 0x20 && c < 0x7f) ? c : '?';
    return out;
  }

  std::string_view data_;
  std::size_t pos_ = 0;
  std::size_t end_ = 0;  // of the current section; 0 before the first
  std::string section_ = "payload";
};

std::string hex(std::uint32_t v) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s = "0x00000000";
  for (int i = 0; i < 8; ++i) s[9 - i] = kDigits[(v >> (4 * i)) & 0xF];
  return s;
}

void writePayload(Writer& w, const ExplorerState& s, const StateMeta& meta) {
  w.begin("META");
  w.i64(meta.saved_unix_ms);
  w.str(meta.label);
  w.vec(s.pose.position);
  w.f64(s.pose.yaw);
  w.f64(s.stamp);
  w.f64(s.map->resolution());
  w.end();

  w.begin("OMAP");
  {
    std::ostringstream cells;
    s.map->writeCells(cells);
    if (!cells) throw StateError("cannot serialise the map");
    w.buffer().append(cells.view());
  }
  w.end();

  w.begin("COVR");
  w.count(static_cast<std::size_t>(s.coverage->size()));
  for (int i = 0; i < s.coverage->size(); ++i) w.points((*s.coverage)[i].vertices());
  w.end();

  // A region's polyhedron is the hull of its points (DerSet makes it so), hence the points.
  w.begin("DERS");
  w.i32(s.ders->nextId());
  w.count(s.ders->regions().size());
  for (const auto& [id, der] : s.ders->regions()) {
    w.i32(id);
    w.points(der.points);
  }
  w.end();

  w.begin("SAMP");
  w.u8(s.last_sample ? 1 : 0);
  w.vec(s.last_sample.value_or(Eigen::Vector3d::Zero()));
  w.end();

  const TopologicalGraph& g = *s.graph.graph;
  w.begin("GRPH");
  w.i32(g.nextId());
  w.count(g.nodes().size());
  for (const auto& [id, n] : g.nodes()) {
    w.i32(id);
    w.u8(n.kind == NodeKind::Frontier ? 1 : 0);
    w.vec(n.position);
    w.count(n.polyhedra.size());
    for (int p : n.polyhedra) w.i32(p);
    w.i32(n.der_id);
    w.f64(n.volume);
  }
  const std::vector<GraphEdge> edges = g.edges();
  w.count(edges.size());
  for (const GraphEdge& e : edges) {
    w.i32(e.a);
    w.i32(e.b);
    w.f64(e.cost);
    w.points(e.path);
  }
  w.i32(s.graph.current_node);
  w.points(s.graph.track);
  w.count(s.graph.given_up.size());
  for (int der : s.graph.given_up) w.i32(der);
  w.end();

  const GoalPlanner::State& p = s.planner;
  w.begin("PLAN");
  w.vec(p.heading);
  w.vec(p.heading_anchor);
  w.u8(p.have_anchor ? 1 : 0);
  w.i32(p.goal_node);
  w.i32(p.goal_der);
  w.str(p.mode);
  w.points(p.path);
  w.count(p.failures.size());
  for (const auto& [der, n] : p.failures) {
    w.i32(der);
    w.i32(n);
  }
  w.count(p.detour_failed.size());
  for (int node : p.detour_failed) w.i32(node);
  w.u8(p.repair_declined_at ? 1 : 0);
  if (p.repair_declined_at) w.vec(*p.repair_declined_at);
  w.vec(p.goal_region_at);
  w.end();
}

StateFile readPayload(Reader& r, const ExplorerParams& params) {
  StateFile f;
  ExplorerState& s = f.state;

  r.begin("META");
  f.meta.saved_unix_ms = r.i64();
  f.meta.label = r.str();
  s.pose.position = r.vec();
  s.pose.yaw = r.f64();
  s.stamp = r.f64();
  const double resolution = r.f64();
  if (std::abs(resolution - params.map.resolution) > 1e-9) {
    throw StateError("checkpoint map resolution " + std::to_string(resolution) +
                     " m differs from the config's " + std::to_string(params.map.resolution) +
                     " m");
  }
  r.end();

  r.begin("OMAP");
  {
    auto map = std::make_shared<OccupancyMap>(params.map);
    if (!map->readCells(r.bytes(r.remaining()))) r.fail("not an octree");
    s.map = std::move(map);
  }
  r.end();

  r.begin("COVR");
  {
    auto coverage = std::make_shared<PolyhedronSet>();
    const std::size_t n = r.count(4);
    for (std::size_t i = 0; i < n; ++i) {
      std::optional<ConvexPolyhedron> hull = ConvexPolyhedron::fromPoints(r.points());
      if (!hull) r.fail("polyhedron " + std::to_string(i) + " has no hull");
      coverage->add(std::move(*hull));
    }
    s.coverage = std::move(coverage);
  }
  r.end();

  r.begin("DERS");
  {
    const int next_id = r.i32();
    std::vector<Der> regions(r.count(8));
    for (Der& der : regions) {
      der.id = r.i32();
      der.points = r.points();
      std::optional<ConvexPolyhedron> hull = ConvexPolyhedron::fromPoints(der.points);
      if (!hull) r.fail("region " + std::to_string(der.id) + " has no hull");
      der.polyhedron = std::move(*hull);
    }
    auto ders = std::make_shared<DerSet>(params.der);
    try {
      ders->restore(std::move(regions), next_id);
    } catch (const std::invalid_argument& e) {
      r.fail(e.what());
    }
    s.ders = std::move(ders);
  }
  r.end();

  r.begin("SAMP");
  {
    const bool have = r.flag();
    const Eigen::Vector3d last = r.vec();
    if (have) s.last_sample = last;
  }
  r.end();

  r.begin("GRPH");
  {
    const int next_id = r.i32();
    std::vector<GraphNode> nodes(r.count(4 + 1 + 24 + 4 + 4 + 8));
    for (GraphNode& n : nodes) {
      n.id = r.i32();
      const std::uint8_t kind = r.u8();
      if (kind > 1) r.fail("node " + std::to_string(n.id) + " of unknown kind");
      n.kind = kind == 1 ? NodeKind::Frontier : NodeKind::Coverage;
      n.position = r.vec();
      n.polyhedra.resize(r.count(4));
      for (int& p : n.polyhedra) {
        p = r.i32();
        if (p < 0 || p >= s.coverage->size()) {
          r.fail("node " + std::to_string(n.id) + " refers to coverage polyhedron " +
                 std::to_string(p) + " of " + std::to_string(s.coverage->size()));
        }
      }
      n.der_id = r.i32();
      n.volume = r.f64();
    }
    std::vector<GraphEdge> edges(r.count(4 + 4 + 8 + 4));
    for (GraphEdge& e : edges) {
      e.a = r.i32();
      e.b = r.i32();
      e.cost = r.f64();
      e.path = r.points();
    }
    try {
      s.graph.graph = std::make_shared<const TopologicalGraph>(
          TopologicalGraph::fromParts(std::move(nodes), std::move(edges), next_id));
    } catch (const std::invalid_argument& e) {
      r.fail(e.what());
    }
    s.graph.current_node = r.i32();
    const GraphNode* current = s.graph.graph->node(s.graph.current_node);
    if (s.graph.current_node != -1 && (current == nullptr || current->kind != NodeKind::Coverage)) {
      r.fail("the current node " + std::to_string(s.graph.current_node) +
             " is not a coverage node of the graph");
    }
    s.graph.track = r.points();
    const std::size_t given_up = r.count(4);
    for (std::size_t i = 0; i < given_up; ++i) s.graph.given_up.insert(r.i32());
  }
  r.end();

  r.begin("PLAN");
  {
    GoalPlanner::State& p = s.planner;
    p.heading = r.vec();
    p.heading_anchor = r.vec();
    p.have_anchor = r.flag();
    p.goal_node = r.i32();
    p.goal_der = r.i32();
    p.mode = r.str();
    p.path = r.points();
    const std::size_t failures = r.count(8);
    for (std::size_t i = 0; i < failures; ++i) {
      const int der = r.i32();
      p.failures[der] = r.i32();
    }
    const std::size_t detour_failed = r.count(4);
    for (std::size_t i = 0; i < detour_failed; ++i) p.detour_failed.insert(r.i32());
    if (r.flag()) p.repair_declined_at = r.vec();
    p.goal_region_at = r.vec();
  }
  r.end();
  if (!r.atEnd()) r.fail("bytes after the last section");
  return f;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) {
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = kCrcTable[(crc ^ p[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

void writeExplorerState(std::ostream& out, const ExplorerState& state, const StateMeta& meta) {
  if (!state.map || !state.coverage || !state.ders || !state.graph.graph) {
    throw StateError("incomplete explorer state: the map, coverage, regions and graph are needed");
  }
  Writer w;
  writePayload(w, state, meta);
  const std::string& payload = w.buffer();
  Writer h;
  h.raw(kMagic, sizeof kMagic);
  h.u32(kStateFormatVersion);
  h.u32(kHeaderBytes);
  h.u64(payload.size());
  h.u32(crc32(payload.data(), payload.size()));
  h.u32(0);
  out.write(h.buffer().data(), static_cast<std::streamsize>(h.buffer().size()));
  out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
  if (!out) throw StateError("cannot write the checkpoint stream");
}

StateFile readExplorerState(std::istream& in, const ExplorerParams& params) {
  std::array<char, kHeaderBytes> header{};
  in.read(header.data(), header.size());
  const auto got = static_cast<std::size_t>(in.gcount());
  if (got == 0) throw StateError("empty file");
  if (got < 8 || std::memcmp(header.data(), kMagic, sizeof kMagic) != 0) {
    throw StateError("not a topex checkpoint (no TPXSTATE magic)");
  }
  if (got < kHeaderBytes) {
    throw StateError("truncated: " + std::to_string(got) + " bytes, shorter than the header");
  }
  auto field = [&](std::size_t at, auto value) {
    std::memcpy(&value, header.data() + at, sizeof value);
    return value;
  };
  const std::uint32_t version = field(8, std::uint32_t{});
  if (version != kStateFormatVersion) {
    throw StateError("format version " + std::to_string(version) + "; this build reads version " +
                     std::to_string(kStateFormatVersion));
  }
  if (field(12, std::uint32_t{}) != kHeaderBytes) throw StateError("corrupt header (header size)");
  const std::uint64_t length = field(16, std::uint64_t{});
  const std::uint32_t stored_crc = field(24, std::uint32_t{});

  // In slices, so that a corrupt length cannot make us allocate it before the file ends.
  std::string payload;
  std::array<char, 1 << 16> chunk{};
  while (payload.size() < length) {
    const std::size_t want =
        static_cast<std::size_t>(std::min<std::uint64_t>(chunk.size(), length - payload.size()));
    in.read(chunk.data(), static_cast<std::streamsize>(want));
    const auto n = static_cast<std::size_t>(in.gcount());
    payload.append(chunk.data(), n);
    if (n < want) break;
  }
  if (payload.size() < length) {
    throw StateError("truncated: the header announces " + std::to_string(length) +
                     " bytes of payload, the file holds " + std::to_string(payload.size()));
  }
  if (in.peek() != std::char_traits<char>::eof()) {
    throw StateError("corrupt: bytes after the announced payload");
  }
  const std::uint32_t crc = crc32(payload.data(), payload.size());
  if (crc != stored_crc) {
    throw StateError("checksum mismatch (stored " + hex(stored_crc) + ", computed " + hex(crc) +
                     "): the file is corrupt");
  }
  Reader r(payload);
  return readPayload(r, params);
}

}  // namespace topex
