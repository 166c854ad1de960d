#include "engine/octomap_io.h"

#include "engine/error.h"
#include "engine/input_file.h"
#include "engine/memory_budget.h"
#include "engine/output_file.h"

#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <memory>
#include <sstream>
#include <vector>

namespace vantage {

namespace {

// liboctomap's OcTree: 16 levels below the root; key k covers [(k - 32768)·res, (k - 32767)·res) per axis.
constexpr int kTreeDepth = 16;
constexpr std::int64_t kKeyOffset = 32768;
constexpr std::int64_t kKeyCount = 65536;
// A loaded world larger than this many 8³ bricks (~800 MB of brick table) would exhaust memory; a hostile or
// whole-planet tree must be loaded through explicit bounds instead.
constexpr std::int64_t kMaxBricks = std::int64_t(1) << 25;
// A uniform 8³ block of keys is one node at this depth (the depth of a world brick when aligned).
constexpr unsigned kBlockDepth = kTreeDepth - 3;

enum class Format { binary, full };  // .bt (occupancy bits only) and .ot (log-odds per node)

const std::string kBinaryMagic = "# Octomap OcTree binary file";
const std::string kFullMagic = "# Octomap OcTree file";

Format format_from_extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const std::string extension = dot == std::string::npos ? std::string() : path.substr(dot);
  if (extension == ".bt") return Format::binary;
  if (extension == ".ot") return Format::full;
  throw InputError(path, 0, "extension", extension.empty() ? "(none)" : extension,
                   "'.bt' (OcTree binary) or '.ot' (OcTree full)");
}

struct Header {
  std::string id;
  std::uint64_t size = 0;  // node count, root and inner nodes included
  double resolution = 0;
  int size_line = 0;
  std::size_t body_offset = 0;  // first byte after the 'data' line
};

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t pos = 0;
  while (pos < line.size()) {
    while (pos < line.size() && std::isspace(static_cast<unsigned char>(line[pos]))) ++pos;
    const std::size_t start = pos;
    while (pos < line.size() && !std::isspace(static_cast<unsigned char>(line[pos]))) ++pos;
    if (pos > start) words.push_back(line.substr(start, pos - start));
  }
  return words;
}

// Stricter than liboctomap's token reader (which skips unknown keywords and reads "0.1abc" as 0.1): every
// header line is a comment, blank, or exactly "keyword value", so what we accept liboctomap reads identically.
Header parse_header(const std::string& path, const std::string& bytes, Format format) {
  const std::string& magic = format == Format::binary ? kBinaryMagic : kFullMagic;
  if (bytes.empty()) throw InputError(path, 1, "header", "empty file", "first line '" + magic + "'");

  Header header;
  bool have_id = false, have_size = false, have_res = false;
  std::size_t pos = 0;
  for (int line_number = 1;; ++line_number) {
    if (pos >= bytes.size())
      throw InputError(path, line_number, "header", "end of file",
                       "a 'data' line ending the header (with id, size and res before it)");
    const std::size_t newline = bytes.find('\n', pos);
    const std::size_t end = newline == std::string::npos ? bytes.size() : newline;
    const std::string_view line(bytes.data() + pos, end - pos);
    pos = newline == std::string::npos ? bytes.size() : newline + 1;

    if (line_number == 1) {
      if (line.compare(0, magic.size(), magic) != 0)
        throw InputError(path, 1, "header", std::string(line), "first line '" + magic + "'");
      continue;
    }
    const auto words = split_words(line);
    if (words.empty() || words[0].front() == '#') continue;
    const std::string keyword(words[0]);
    if (keyword == "data") {
      if (words.size() != 1) throw InputError(path, line_number, "data", std::string(line), "'data' alone");
      if (!have_id || !have_size || !have_res)
        throw InputError(path, line_number, !have_id ? "id" : !have_size ? "size" : "res", "missing",
                         "'id', 'size' and 'res' lines before 'data'");
      header.body_offset = pos;
      return header;
    }
    if (keyword != "id" && keyword != "size" && keyword != "res")
      throw InputError(path, line_number, keyword, std::string(line), "one of 'id', 'size', 'res', 'data' or a # comment");
    if (words.size() != 2)
      throw InputError(path, line_number, keyword, std::string(line), "'" + keyword + " <value>'");
    const std::string_view value = words[1];
    bool& seen = keyword == "id" ? have_id : keyword == "size" ? have_size : have_res;
    if (seen) throw InputError(path, line_number, keyword, std::string(value), "one '" + keyword + "' line");
    seen = true;

    if (keyword == "id") {
      header.id = std::string(value);
      if (header.id != "OcTree")
        throw InputError(path, line_number, "id", std::string(value), "'OcTree' (other tree types are not supported)");
    } else if (keyword == "size") {
      std::uint64_t size = 0;
      const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), size);
      if (ec != std::errc() || ptr != value.data() + value.size() ||
          size > std::numeric_limits<std::uint32_t>::max())
        throw InputError(path, line_number, "size", std::string(value), "a node count from 0 to 4294967295");
      header.size = size;
      header.size_line = line_number;
    } else {
      double res = 0;
      const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), res);
      if (ec != std::errc() || ptr != value.data() + value.size() || !std::isfinite(res) || !(res > 0))
        throw InputError(path, line_number, "res", std::string(value), "a finite resolution > 0 in metres");
      if (!(res >= kMinResolution && res <= kMaxResolution))
        throw InputError(path, line_number, "res", std::string(value), kResolutionRange);
      header.resolution = res;
    }
  }
}

std::string at_byte(std::size_t offset) { return "byte offset " + std::to_string(offset); }

// A node record whose children have not all been read yet; the stack of these replaces liboctomap's recursion.
struct PendingNode {
  int depth;
  int children_with_records;
};

// Reads the root record and then, depth first, the records of every child that has one. read_record(depth) reads
// the record at the current offset and pushes it onto `stack`.
template <typename ReadRecord>
void walk_depth_first(std::vector<PendingNode>& stack, ReadRecord& read_record) {
  read_record(0);
  while (!stack.empty()) {
    PendingNode& top = stack.back();
    if (top.children_with_records == 0) {
      stack.pop_back();
      continue;
    }
    --top.children_with_records;
    read_record(top.depth + 1);  // invalidates `top`
  }
}

void expect_end_of_body(const std::string& path, const std::string& bytes, std::size_t offset) {
  if (offset != bytes.size())
    throw InputError(path, 0, "body", "trailing bytes from " + at_byte(offset),
                     "the file to end after the last node record");
}

// .bt body (OccupancyOcTreeBase::readBinaryNode): per inner node two bytes, children 0-3 then 4-7, child i in
// bits 2i (low) and 2i+1: 0 = no child, 1 = free leaf, 2 = occupied leaf, 3 = inner node whose record follows
// (depth first, in child order). Returns the number of nodes.
std::uint64_t walk_binary_body(const std::string& path, const std::string& bytes, std::size_t offset) {
  std::uint64_t nodes = 1;  // the root
  std::vector<PendingNode> stack;
  auto read_record = [&](int depth) {
    if (bytes.size() - offset < 2)
      throw InputError(path, 0, "body", "truncated at " + at_byte(bytes.size()),
                       "a 2-byte node record starting at " + at_byte(offset));
    int inner = 0, any = 0;
    for (int b = 0; b < 2; ++b) {
      const auto bits = static_cast<unsigned char>(bytes[offset + b]);
      for (int i = 0; i < 4; ++i) {
        const unsigned code = (bits >> (2 * i)) & 3u;
        any += code != 0;
        inner += code == 3;
      }
    }
    // liboctomap would give a childless inner node the log-odds -FLT_MAX, and a childless root reads back
    // occupied whatever it was, so neither is a tree it can represent.
    if (any == 0)
      throw InputError(path, 0, "body", "inner node without children at " + at_byte(offset),
                       "at least one child per inner node record");
    if (inner > 0 && depth + 1 >= kTreeDepth)
      throw InputError(path, 0, "body", "node deeper than the tree at " + at_byte(offset),
                       "at most " + std::to_string(kTreeDepth) + " levels below the root (OcTree depth)");
    nodes += std::uint64_t(any);
    offset += 2;
    stack.push_back({depth, inner});
  };
  walk_depth_first(stack, read_record);
  expect_end_of_body(path, bytes, offset);
  return nodes;
}

// .ot body (OcTreeBaseImpl::readNodesRecurs): per node a float log-odds, then one byte whose bit i says child i
// has a record (depth first, in child order). Returns the number of nodes.
std::uint64_t walk_full_body(const std::string& path, const std::string& bytes, std::size_t offset) {
  constexpr std::size_t kRecordBytes = sizeof(float) + 1;
  std::uint64_t nodes = 0;
  std::vector<PendingNode> stack;
  auto read_record = [&](int depth) {
    if (bytes.size() - offset < kRecordBytes)
      throw InputError(path, 0, "body", "truncated at " + at_byte(bytes.size()),
                       "a 5-byte node record starting at " + at_byte(offset));
    float log_odds;
    std::memcpy(&log_odds, bytes.data() + offset, sizeof log_odds);
    if (!std::isfinite(log_odds))
      throw InputError(path, 0, "body", quote_number(log_odds) + " at " + at_byte(offset), "finite log-odds");
    const auto children = static_cast<unsigned char>(bytes[offset + sizeof(float)]);
    if (children != 0 && depth >= kTreeDepth)
      throw InputError(path, 0, "body", "node deeper than the tree at " + at_byte(offset),
                       "at most " + std::to_string(kTreeDepth) + " levels below the root (OcTree depth)");
    ++nodes;
    offset += kRecordBytes;
    stack.push_back({depth, std::popcount(children)});
  };
  walk_depth_first(stack, read_record);
  expect_end_of_body(path, bytes, offset);
  return nodes;
}

std::unique_ptr<octomap::OcTree> read_validated_tree(const std::string& path, std::string bytes, Format format,
                                                     const Header& header) {
  // An empty .ot has no root record, yet AbstractOcTree::read would read one; nothing to read anyway.
  if (header.size == 0) return std::make_unique<octomap::OcTree>(header.resolution);
  std::istringstream stream(std::move(bytes), std::ios::in | std::ios::binary);
  if (format == Format::binary) {
    // The body alone (the header is parsed above): OcTree::readBinary would also print "Reading binary octree type
    // OcTree" on stderr, into the command's own output.
    auto tree = std::make_unique<octomap::OcTree>(header.resolution);
    stream.seekg(std::streamoff(header.body_offset));
    if (tree->readBinaryData(stream) && tree->size() == header.size) return tree;
  } else {
    std::unique_ptr<octomap::AbstractOcTree> tree(octomap::AbstractOcTree::read(stream));
    if (auto* octree = dynamic_cast<octomap::OcTree*>(tree.get())) {
      tree.release();
      return std::unique_ptr<octomap::OcTree>(octree);
    }
  }
  throw InputError(path, 0, "body", "rejected by liboctomap", "a tree liboctomap reads (it passed validation)");
}

void check_brick_budget(const std::string& path, const Eigen::Array3d& dims) {
  double bricks = 1;
  for (int axis = 0; axis < 3; ++axis) {
    if (!(dims[axis] <= (1 << 20)))
      throw InputError(path, 0, "bounds", quote_number(dims[axis]) + " voxels along axis " + std::to_string(axis),
                       "at most 1048576 voxels per axis");
    bricks *= std::ceil(dims[axis] / kBrickEdge);
  }
  if (bricks > double(kMaxBricks))
    throw InputError(path, 0, "bounds",
                     quote_number(dims.x()) + "x" + quote_number(dims.y()) + "x" + quote_number(dims.z()) + " voxels",
                     "at most " + std::to_string(kMaxBricks) + " bricks of 8^3 voxels (give smaller bounds)");
}

// World's own checks (its arguments, its memory budget) throw without a file name; the user needs to know which
// load failed.
template <typename Build>
auto naming_file(const std::string& path, Build build) {
  try {
    return build();
  } catch (const InputError& error) {
    throw in_file(error, path);
  }
}

// What liboctomap's tree of `nodes` nodes takes besides the file's bytes: a node is a 4-byte value and a pointer
// to its children's array of 8 pointers, which every inner node has (so at most 16 + 64 bytes a node).
constexpr std::uint64_t kOctreeBytesPerNode = 80;

// Lets the writer place a uniform 8³ block as one node instead of 512 voxels, which liboctomap's public API
// (setNodeValue/updateNode reach depth 16 only) cannot do.
class BlockOcTree : public octomap::OcTree {
 public:
  using octomap::OcTree::OcTree;

  // The node at `depth` on the path to key, created as needed, takes `log_odds`; its children stay (none here).
  void set_node(const octomap::OcTreeKey& key, unsigned depth, float log_odds) {
    if (!root) {
      root = new octomap::OcTreeNode();
      ++tree_size;
      size_changed = true;
    }
    octomap::OcTreeNode* node = root;
    for (unsigned level = 0; level < depth; ++level) {
      const unsigned child = octomap::computeChildIdx(key, int(tree_depth) - 1 - int(level));
      node = nodeChildExists(node, child) ? getNodeChild(node, child) : createNodeChild(node, child);
    }
    node->setLogOdds(log_odds);
  }
};


// ---- Landmark voxels beside the tree (an OcTree keeps occupancy only) ----

const std::string kLandmarkHeader = "x,y,z,id";

// Every landmark voxel of `world` as CSV rows of its centre and id, after a comment naming the map; `rows` counts
// them.
std::string landmark_sidecar_text(const World& world, const std::string& map_path, std::size_t& rows) {
  // The map's name in the comment, without a byte that would end the comment line.
  std::string name = std::filesystem::path(map_path).filename().string();
  for (char& c : name)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  rows = 0;
  std::string text = "# Landmark voxels of " + name +
                     " (written by Vantage): voxel centre x,y,z in metres and landmark id. Every voxel named here is "
                     "occupied in the map; Vantage reads this file whenever it loads the map.\n" + kLandmarkHeader +
                     "\n";
  const Eigen::Vector3i dims = world.dims();
  char number[32];
  auto append = [&](double value, char after) {
    const auto end = std::to_chars(number, number + sizeof number, value).ptr;  // shortest that reads back the same
    text.append(number, end).push_back(after);
  };
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      for (int x = 0; x < dims.x(); ++x) {
        const Cell cell = world.at({x, y, z});
        if (cell.label != Label::landmark) continue;
        const Eigen::Vector3d centre = world.centre({x, y, z});
        append(centre.x(), ','), append(centre.y(), ','), append(centre.z(), ',');
        text += std::to_string(cell.landmark_id) + "\n";
        ++rows;
      }
  return text;
}

// Marks the voxels of `sidecar` as landmarks of `world` (loaded from the tree beside it). A voxel outside the
// world (a map loaded with narrower bounds) is outside what was asked for, as the tree's own leaves there are.
void apply_landmark_sidecar(const std::string& sidecar, World& world) {
  const std::string text = read_input_file(sidecar, "landmark file of an OctoMap", kMaxTextInputBytes);
  std::size_t start = 0;
  int line_number = 0;
  bool header_seen = false;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + start, end - start);
    start = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() || line.front() == '#') continue;
    if (!header_seen) {
      if (line != kLandmarkHeader) throw InputError(sidecar, line_number, "header", std::string(line), kLandmarkHeader);
      header_seen = true;
      continue;
    }
    double values[3];
    unsigned long id = 0;
    const char* at = line.data();
    const char* const stop = line.data() + line.size();
    const char* names[4] = {"x", "y", "z", "id"};
    for (int field = 0; field < 4; ++field) {
      const char* comma = std::find(at, stop, ',');
      if ((field < 3) != (comma != stop))
        throw InputError(sidecar, line_number, "row", std::string(line), "4 comma-separated values x,y,z,id");
      const std::string_view cell(at, std::size_t(comma - at));
      std::from_chars_result parsed;
      if (field < 3) {
        parsed = std::from_chars(cell.data(), cell.data() + cell.size(), values[field]);
        if (parsed.ec != std::errc() || parsed.ptr != cell.data() + cell.size() || !std::isfinite(values[field]))
          throw InputError(sidecar, line_number, names[field], std::string(cell), "a finite number of metres");
      } else {
        parsed = std::from_chars(cell.data(), cell.data() + cell.size(), id);
        if (parsed.ec != std::errc() || parsed.ptr != cell.data() + cell.size() || id < 1 || id > 65535)
          throw InputError(sidecar, line_number, names[field], std::string(cell), "a landmark id of 1 to 65535");
      }
      at = comma == stop ? stop : comma + 1;
    }
    const Eigen::Vector3d point(values[0], values[1], values[2]);
    const Eigen::Vector3d in_voxels = (point - world.origin()) / world.resolution();
    const Eigen::Vector3d rounded = in_voxels.array().floor() + 0.5;
    if (((in_voxels - rounded).array().abs() > 1e-6).any())
      throw InputError(sidecar, line_number, "x,y,z", std::string(line.substr(0, line.rfind(','))),
                       "a voxel centre of the map's grid (resolution " + quote_number(world.resolution()) + ")");
    if (!((in_voxels.array() >= -1e9).all() && (in_voxels.array() <= 1e9).all())) continue;
    const Eigen::Vector3i voxel = in_voxels.array().floor().cast<int>();
    if (!world.contains(voxel)) continue;
    if (world.at(voxel).label != Label::occupied)
      throw InputError(sidecar, line_number, "x,y,z", std::string(line.substr(0, line.rfind(','))),
                       std::string("a voxel the map has occupied (this one is ") +
                           (world.at(voxel).label == Label::landmark ? "a landmark already" : to_string(world.at(voxel).label)) +
                           "): the landmark file belongs to another map");
    world.set(voxel, Cell::landmark(std::uint16_t(id)));
  }
  if (!header_seen) throw InputError(sidecar, 0, "header", "missing", kLandmarkHeader);
}

}  // namespace

std::string landmark_file_of(const std::string& map_path) { return map_path + ".landmarks.csv"; }

World load_octomap(const std::string& path, const std::optional<Eigen::AlignedBox3d>& bounds) {
  const Format format = format_from_extension(path);
  std::string bytes = read_input_file(path, "OctoMap file", kMaxMapInputBytes);
  const Header header = parse_header(path, bytes, format);

  // liboctomap's readers recurse once per level and read past the end without noticing, so the body is checked
  // here, iteratively, before they see it.
  if (header.size == 0) {
    if (header.body_offset != bytes.size())
      throw InputError(path, 0, "body", "trailing bytes from " + at_byte(header.body_offset),
                       "no node records after 'size 0'");
  } else {
    const std::uint64_t nodes = format == Format::binary ? walk_binary_body(path, bytes, header.body_offset)
                                                         : walk_full_body(path, bytes, header.body_offset);
    if (nodes != header.size)
      throw InputError(path, header.size_line, "size", std::to_string(header.size),
                       "the " + std::to_string(nodes) + " nodes the body holds");
    check_memory_estimate(path, "memory", bytes.size() + nodes * kOctreeBytesPerNode,
                          "the file and the tree of " + std::to_string(nodes) + " nodes liboctomap builds from it");
  }
  const auto tree = read_validated_tree(path, std::move(bytes), format, header);
  const double resolution = tree->getResolution();

  std::optional<World> world;
  Eigen::Matrix<std::int64_t, 3, 1> world_key;  // octomap key of world voxel (0,0,0)
  if (bounds) {
    const Eigen::AlignedBox3d& box = *bounds;
    if (!box.min().allFinite() || !box.max().allFinite() || (box.min().array() >= box.max().array()).any())
      throw InputError(path, 0, "bounds", "min (" + quote_number(box.min().x()) + ", " + quote_number(box.min().y()) +
                                              ", " + quote_number(box.min().z()) + ") max (" +
                                              quote_number(box.max().x()) + ", " + quote_number(box.max().y()) +
                                              ", " + quote_number(box.max().z()) + ")",
                       "finite bounds with min < max on every axis");
    check_brick_budget(path, (box.max() / resolution).array().ceil() - (box.min() / resolution).array().floor());
    world = naming_file(path, [&] { return World::covering(box, resolution, Cell::unknown()); });
    const Eigen::Vector3d origin_in_voxels = world->origin() / resolution;
    // Beyond ±2^40 voxels the world cannot overlap the tree's ±2^15; the leaves below then all miss it.
    world_key = (origin_in_voxels.array().abs() < std::ldexp(1.0, 40)).all()
                    ? Eigen::Matrix<std::int64_t, 3, 1>(origin_in_voxels.array().round().cast<std::int64_t>() +
                                                        kKeyOffset)
                    : Eigen::Matrix<std::int64_t, 3, 1>::Constant(std::int64_t(1) << 50);
  } else {
    if (tree->size() == 0)
      throw InputError(path, 0, "size", "0", "a tree with at least one node (or explicit bounds)");
    // The key range of the leaves is the metric bounding box (getMetricMin/Max) without its rounding error.
    Eigen::Matrix<std::int64_t, 3, 1> key_min = Eigen::Matrix<std::int64_t, 3, 1>::Constant(kKeyCount);
    Eigen::Matrix<std::int64_t, 3, 1> key_max = Eigen::Matrix<std::int64_t, 3, 1>::Constant(0);
    for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
      const octomap::OcTreeKey key = it.getIndexKey();
      const std::int64_t edge = std::int64_t(1) << (kTreeDepth - int(it.getDepth()));
      for (int axis = 0; axis < 3; ++axis) {
        key_min[axis] = std::min<std::int64_t>(key_min[axis], key[axis]);
        key_max[axis] = std::max<std::int64_t>(key_max[axis], key[axis] + edge);
      }
    }
    const Eigen::Matrix<std::int64_t, 3, 1> dims = key_max - key_min;
    check_brick_budget(path, dims.cast<double>().array());
    world = naming_file(path, [&] {
      return World((key_min.array() - kKeyOffset).cast<double>() * resolution, resolution, dims.cast<int>(),
                   Cell::unknown());
    });
    world_key = key_min;
  }

  const Eigen::Matrix<std::int64_t, 3, 1> dims = world->dims().cast<std::int64_t>();
  naming_file(path, [&] {
    for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
      const octomap::OcTreeKey key = it.getIndexKey();
      const std::int64_t edge = std::int64_t(1) << (kTreeDepth - int(it.getDepth()));
      Eigen::Vector3i lo, hi;
      bool inside = true;
      for (int axis = 0; axis < 3; ++axis) {
        const std::int64_t first = key[axis] - world_key[axis];
        const std::int64_t last = std::min(first + edge, dims[axis]);
        if (last <= 0 || first >= dims[axis]) inside = false;
        lo[axis] = int(std::clamp<std::int64_t>(first, 0, dims[axis]));
        hi[axis] = int(std::max<std::int64_t>(last, 0));
      }
      if (!inside) continue;
      const Cell cell = tree->isNodeOccupied(*it) ? Cell::occupied() : Cell::free();
      if (edge == 1)
        world->set(lo, cell);
      else
        world->fill(lo, hi, cell);
    }
  });
  if (input_path_exists(landmark_file_of(path))) apply_landmark_sidecar(landmark_file_of(path), *world);
  return std::move(*world);
}

void save_octomap(const World& world, const std::string& path) {
  const Format format = format_from_extension(path);
  const double resolution = world.resolution();
  const Eigen::Vector3d origin_in_voxels = world.origin() / resolution;
  const Eigen::Vector3d rounded = origin_in_voxels.array().round();
  if (((origin_in_voxels - rounded).array().abs() > 1e-6).any())
    throw InputError(path, 0, "origin",
                     quote_number(world.origin().x()) + ", " + quote_number(world.origin().y()) + ", " +
                         quote_number(world.origin().z()),
                     "voxel faces on multiples of the resolution " + quote_number(resolution) + " (the OctoMap grid)");
  Eigen::Matrix<std::int64_t, 3, 1> world_key;
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(rounded[axis]) > double(kKeyCount))
      throw InputError(path, 0, "origin", quote_number(world.origin()[axis]),
                       "a world inside the OctoMap key range of +-32768 voxels around 0");
    world_key[axis] = std::int64_t(rounded[axis]) + kKeyOffset;
    if (world_key[axis] < 0 || world_key[axis] + world.dims()[axis] > kKeyCount)
      throw InputError(path, 0, "origin", quote_number(world.origin()[axis]),
                       "a world inside the OctoMap key range of +-32768 voxels around 0");
  }

  BlockOcTree tree(resolution);
  const float occupied_log_odds = tree.getClampingThresMaxLog();
  const float free_log_odds = tree.getClampingThresMinLog();
  auto log_odds_of = [&](Cell cell) { return cell.is_solid() ? occupied_log_odds : free_log_odds; };

  std::vector<std::optional<Cell>> brick_uniform(std::size_t(world.brick_count()));
  for (std::int64_t b = 0; b < world.brick_count(); ++b) brick_uniform[std::size_t(b)] = world.uniform_cell(b);

  // Walk the tree's 8³ key blocks (world bricks line up with them only when the origin key is a multiple of 8):
  // a block lying in uniform bricks becomes one node, unknown ones are skipped, the rest goes voxel by voxel.
  const Eigen::Vector3i dims = world.dims();
  Eigen::Vector3i block_first, block_last;
  for (int axis = 0; axis < 3; ++axis) {
    block_first[axis] = int(world_key[axis] / kBrickEdge);
    block_last[axis] = int((world_key[axis] + dims[axis] - 1) / kBrickEdge);
  }
  for (int bz = block_first.z(); bz <= block_last.z(); ++bz)
    for (int by = block_first.y(); by <= block_last.y(); ++by)
      for (int bx = block_first.x(); bx <= block_last.x(); ++bx) {
        const Eigen::Vector3i block_key = Eigen::Vector3i(bx, by, bz) * kBrickEdge;
        const Eigen::Vector3i voxel_lo = block_key - world_key.cast<int>();
        const Eigen::Vector3i from = voxel_lo.cwiseMax(0);
        const Eigen::Vector3i to = (voxel_lo + Eigen::Vector3i::Constant(kBrickEdge)).cwiseMin(dims);
        const bool whole_block = from == voxel_lo && to == voxel_lo + Eigen::Vector3i::Constant(kBrickEdge);

        std::optional<Cell> shared = brick_uniform[std::size_t(world.brick_index(from / kBrickEdge))];
        const Eigen::Vector3i brick_lo = from / kBrickEdge, brick_hi = (to - Eigen::Vector3i::Ones()) / kBrickEdge;
        for (int z = brick_lo.z(); z <= brick_hi.z() && shared; ++z)
          for (int y = brick_lo.y(); y <= brick_hi.y() && shared; ++y)
            for (int x = brick_lo.x(); x <= brick_hi.x() && shared; ++x)
              if (brick_uniform[std::size_t(world.brick_index({x, y, z}))] != shared) shared.reset();
        if (shared && shared->label == Label::unknown) continue;
        if (shared && whole_block) {
          const octomap::OcTreeKey key(octomap::key_type(block_key.x()), octomap::key_type(block_key.y()),
                                       octomap::key_type(block_key.z()));
          tree.set_node(key, kBlockDepth, log_odds_of(*shared));
          continue;
        }
        for (int z = from.z(); z < to.z(); ++z)
          for (int y = from.y(); y < to.y(); ++y)
            for (int x = from.x(); x < to.x(); ++x) {
              const Cell cell = world.at({x, y, z});
              if (cell.label == Label::unknown) continue;
              const octomap::OcTreeKey key(octomap::key_type(world_key.x() + x), octomap::key_type(world_key.y() + y),
                                           octomap::key_type(world_key.z() + z));
              tree.set_node(key, kTreeDepth, log_odds_of(cell));
            }
      }
  tree.updateInnerOccupancy();
  tree.prune();

  std::ostringstream serialised(std::ios::out | std::ios::binary);
  bool written;
  if (format == Format::binary) {
    // OcTree::writeBinary's header and body, as liboctomap writes them, without the " done." it prints on stderr.
    tree.toMaxLikelihood();
    tree.prune();
    serialised << kBinaryMagic << "\n# (feel free to add / change comments, but leave the first line as it is!)\n#\n"
               << "id " << tree.getTreeType() << "\nsize " << tree.size() << "\nres " << tree.getResolution()
               << "\ndata\n";
    written = bool(tree.writeBinaryData(serialised));
  } else {
    written = tree.write(serialised);
  }
  if (!written || !serialised) throw InputError(path, 0, "world", "not serialisable", "a tree liboctomap can write");
  // The landmarks go beside the tree; a landmark file left from an earlier map of this name would be read back
  // with this one, so it goes.
  std::size_t landmark_rows = 0;
  std::string landmarks = landmark_sidecar_text(world, path, landmark_rows);
  if (landmark_rows > 0) {
    write_files_atomically({{path, std::move(serialised).str()}, {landmark_file_of(path), std::move(landmarks)}});
  } else {
    write_file_atomically(path, std::move(serialised).str());
    std::error_code ignored;
    std::filesystem::remove(landmark_file_of(path), ignored);
  }
}

}  // namespace vantage
