// Header checks for the point-cloud and mesh formats whose libraries trust their headers, run
// before the bytes are handed over (fuzzing findings, fuzz/findings/README.md): PCL's PCD
// reader crashes on an empty file and allocates for a POINTS count the data cannot hold;
// Assimp's PLY reader loops, growing without bound, on a header without end_header; its
// COLLADA reader allocates gigabytes for an index list with a stray character in it.

#include "world_sources.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace topex::worlds_detail {

namespace {

constexpr std::uintmax_t kMaxHeaderBytes = 64 * 1024;  // far beyond any real header

}  // namespace

void checkPcdHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::map<std::string, std::vector<std::string>> keys;
  std::string line;
  std::uintmax_t header_bytes = 0;
  while (header_bytes < kMaxHeaderBytes && std::getline(in, line)) {
    header_bytes += line.size() + 1;
    std::istringstream words(line);
    std::string key, word;
    if (!(words >> key) || key[0] == '#') continue;
    static const std::set<std::string> kKeys = {"VERSION", "FIELDS", "SIZE", "TYPE",  "COUNT",
                                                "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (kKeys.count(key) == 0) fail(path, "PCD header: unknown line '" + key + "'");
    auto& values = keys[key];
    while (words >> word) values.push_back(word);
    if (key == "DATA") break;
  }
  const auto bad = [&](const std::string& why) { fail(path, "PCD header: " + why); };
  const auto one = [&](const std::string& key, bool required) -> std::uint64_t {
    const auto it = keys.find(key);
    if (it == keys.end()) {
      if (required) bad("no " + key);
      return 1;
    }
    std::uint64_t v = 0;
    const std::string& text = it->second.empty() ? std::string() : it->second[0];
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (it->second.size() != 1 || ec != std::errc() || end != text.data() + text.size()) {
      bad(key + " must be one whole number");
    }
    return v;
  };
  if (keys.count("DATA") == 0 || keys["DATA"].size() != 1) bad("no DATA line");
  const std::string data = keys["DATA"][0];
  const std::vector<std::string>& fields = keys["FIELDS"];
  const std::vector<std::string>& sizes = keys["SIZE"];
  const std::vector<std::string>& types = keys["TYPE"];
  const std::vector<std::string> counts =
      keys.count("COUNT") != 0 ? keys["COUNT"] : std::vector<std::string>(fields.size(), "1");
  if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size() ||
      counts.size() != fields.size()) {
    bad("FIELDS, SIZE, TYPE and COUNT must list the same number of fields");
  }
  for (const char* axis : {"x", "y", "z"}) {
    if (std::find(fields.begin(), fields.end(), axis) == fields.end()) {
      bad("no field " + std::string(axis));
    }
  }
  std::uint64_t point_bytes = 0, values = 0;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    const std::string& size = sizes[f];
    const std::string& type = types[f];
    std::uint64_t count = 0;
    const auto [end, ec] =
        std::from_chars(counts[f].data(), counts[f].data() + counts[f].size(), count);
    if ((size != "1" && size != "2" && size != "4" && size != "8") ||
        (type != "I" && type != "U" && type != "F") || ec != std::errc() ||
        end != counts[f].data() + counts[f].size() || count == 0 || count > 1024) {
      bad("field '" + fields[f] + "' has a bad SIZE, TYPE or COUNT");
    }
    point_bytes += static_cast<std::uint64_t>(size[0] - '0') * count;
    values += count;
  }
  const std::uint64_t width = one("WIDTH", true), height = one("HEIGHT", false);
  constexpr std::uint64_t kMaxSide = std::uint64_t{1} << 31;
  if (width == 0 || height == 0 || width > kMaxSide || height > kMaxSide) {
    bad("no points, or a WIDTH or HEIGHT out of range");
  }
  const std::uint64_t n = width * height;
  if (keys.count("POINTS") != 0 && one("POINTS", false) != n) bad("POINTS is not WIDTH x HEIGHT");
  std::error_code ec;
  const std::uintmax_t file_bytes = std::filesystem::file_size(path, ec);
  const std::uint64_t body = !ec && file_bytes > header_bytes ? file_bytes - header_bytes : 0;
  if (data == "ascii") {  // at least a digit and a separator per value
    if (n > (body + 1) / (2 * values)) bad("the data cannot hold " + std::to_string(n) + " points");
  } else if (data == "binary") {
    if (n > body / point_bytes) bad("the data cannot hold " + std::to_string(n) + " points");
  } else if (data == "binary_compressed") {
    std::uint32_t sizes_le[2] = {0, 0};
    in.read(reinterpret_cast<char*>(sizes_le), sizeof sizes_le);
    if (!in || body < 8 || sizes_le[0] > body - 8 || n > UINT32_MAX / point_bytes ||
        sizes_le[1] != n * point_bytes) {
      bad("the compressed data does not match " + std::to_string(n) + " points");
    }
  } else {
    bad("DATA must be ascii, binary or binary_compressed");
  }
}


void checkPlyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const auto bad = [&](const std::string& why) { fail(path, "PLY header: " + why); };
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) bad("does not start with 'ply'");
  std::uintmax_t header_bytes = line.size() + 1;
  bool ascii = false, have_format = false, ended = false;
  std::uint64_t min_body = 0;  // bytes the declared elements need at the least
  std::uint64_t count = 0, element_bytes = 0;
  const auto close_element = [&] {
    if (element_bytes != 0 && count > (std::uint64_t{1} << 40) / element_bytes) {
      bad("an element count too large");
    }
    min_body += count * element_bytes;
    count = 0;
    element_bytes = 0;
  };
  static const std::map<std::string, std::uint64_t> kSizes = {
      {"char", 1},  {"uchar", 1},  {"short", 2},   {"ushort", 2},  {"int", 4},
      {"uint", 4},  {"float", 4},  {"double", 8},  {"int8", 1},    {"uint8", 1},
      {"int16", 2}, {"uint16", 2}, {"int32", 4},   {"uint32", 4},  {"float32", 4},
      {"float64", 8}};
  const auto size_of = [&](const std::string& type) {
    const auto it = kSizes.find(type);
    if (it == kSizes.end()) bad("unknown property type '" + type + "'");
    return it->second;
  };
  while (header_bytes < kMaxHeaderBytes && std::getline(in, line)) {
    header_bytes += line.size() + 1;
    std::istringstream words(line);
    std::string key;
    if (!(words >> key) || key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      std::string format;
      words >> format;
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") {
        bad("unknown format '" + format + "'");
      }
      ascii = format == "ascii";
      have_format = true;
    } else if (key == "element") {
      close_element();
      std::string name;
      if (!(words >> name >> count)) bad("an element without a name and a count");
    } else if (key == "property") {
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type;
        size_of(item_type);
        const std::uint64_t count_bytes = size_of(count_type);
        element_bytes += ascii ? 2 : count_bytes;
      } else {
        const std::uint64_t bytes = size_of(type);
        element_bytes += ascii ? 2 : bytes;
      }
    } else {
      bad("unknown line '" + key + "'");
    }
  }
  if (!have_format) bad("no format line");
  if (!ended) bad("no end_header within " + std::to_string(kMaxHeaderBytes) + " bytes");
  close_element();
  std::error_code ec;
  const std::uintmax_t file_bytes = std::filesystem::file_size(path, ec);
  const std::uint64_t body = !ec && file_bytes > header_bytes ? file_bytes - header_bytes : 0;
  if (min_body > body + 1) bad("the data is too short for the elements the header declares");
}

void checkColladaLists(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The number lists: what Assimp parses with atoi/atof, sizing arrays from what it reads.
  for (const std::string tag : {"p", "vcount", "v", "float_array", "int_array"}) {
    const std::string open = "<" + tag;
    for (std::size_t at = text.find(open); at != std::string::npos; at = text.find(open, at + 1)) {
      const std::size_t after = at + open.size();
      const auto space = [&](std::size_t i) {
        return std::isspace(static_cast<unsigned char>(text[i])) != 0;
      };
      if (after >= text.size() || (text[after] != '>' && !space(after))) {
        continue;  // <param, <polylist, <vertices: another element
      }
      const std::size_t begin = text.find('>', after);
      const std::size_t end = begin == std::string::npos ? begin : text.find('<', begin);
      if (end == std::string::npos) fail(path, "COLLADA: <" + tag + "> is not closed");
      for (std::size_t i = begin + 1; i < end; ++i) {
        const char c = text[i];
        if (!std::isdigit(static_cast<unsigned char>(c)) && !space(i) &&
            std::string_view("+-.eE").find(c) == std::string_view::npos) {
          fail(path, "COLLADA: <" + tag + "> holds a character that is not part of a number");
        }
      }
    }
  }
}

}  // namespace topex::worlds_detail
