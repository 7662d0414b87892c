// Mesh file reading. STL and OBJ are parsed here because they are what robot descriptions mostly ship
// and because assimp's STL reader decides binary vs ASCII by the "solid" header, which misreads the many
// binary STLs (SolidWorks exports, Unitree G1) whose header starts with "solid". Everything else goes
// through assimp.
#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "simplan/error.hpp"
#include "simplan/geometry.hpp"

namespace simplan::geometry {
namespace {

[[noreturn]] void fail(const std::string& path, int line, const std::string& message) {
  throw Error(path, line, "", message);
}

std::string lowerExtension(const std::string& path) {
  const auto slash = path.find_last_of("/\\");
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// fopen succeeds on a directory on Linux, so that case is caught by name first.
std::FILE* openForReading(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(path, 0, "cannot read mesh file: is a directory");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) fail(path, 0, std::string("cannot open mesh file: ") + std::strerror(errno));
  return f;
}

// One fread for the whole file: the binary STL path then only walks memory.
std::string readWholeFile(const std::string& path) {
  std::FILE* f = openForReading(path);
  std::string data;
  bool ok = std::fseek(f, 0, SEEK_END) == 0;
  const long size = ok ? std::ftell(f) : -1;
  ok = ok && size >= 0 && std::fseek(f, 0, SEEK_SET) == 0;
  if (ok) {
    data.resize(static_cast<size_t>(size));
    ok = size == 0 || std::fread(data.data(), 1, data.size(), f) == data.size();
  }
  std::fclose(f);
  if (!ok) fail(path, 0, "cannot read mesh file (I/O error or not a regular file)");
  return data;
}

// STL repeats every vertex once per triangle; merging bitwise-identical ones gives the shared-vertex
// mesh the other readers produce and cuts the work of the convex hull downstream by about six.
class VertexMerger {
 public:
  explicit VertexMerger(TriangleMesh& mesh, size_t expected) : mesh_(mesh) { index_.reserve(expected); }

  int add(const Vec3& v) {
    Key key;
    std::memcpy(key.data(), v.data(), sizeof(key));
    const auto [it, inserted] = index_.try_emplace(key, static_cast<int>(mesh_.vertices.size()));
    if (inserted) mesh_.vertices.push_back(v);
    return it->second;
  }

 private:
  using Key = std::array<std::uint64_t, 3>;
  struct KeyHash {
    size_t operator()(const Key& k) const noexcept {
      std::uint64_t h = 0x9e3779b97f4a7c15ULL;
      for (std::uint64_t w : k) {
        h = (h ^ w) * 0xff51afd7ed558ccdULL;
        h ^= h >> 32;
      }
      return static_cast<size_t>(h);
    }
  };
  TriangleMesh& mesh_;
  std::unordered_map<Key, int, KeyHash> index_;
};

std::uint32_t readU32le(const unsigned char* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

float readF32le(const unsigned char* p) {
  const std::uint32_t bits = readU32le(p);
  float f;
  std::memcpy(&f, &bits, sizeof(f));
  return f;
}

bool isBinaryStlSize(const std::string& data) {
  if (data.size() < 84) return false;
  const std::uint64_t n = readU32le(reinterpret_cast<const unsigned char*>(data.data()) + 80);
  return 84 + 50 * n == data.size();
}

TriangleMesh parseBinaryStl(const std::string& path, const std::string& data) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  const std::uint32_t n = readU32le(bytes + 80);
  TriangleMesh mesh;
  mesh.triangles.reserve(n);
  VertexMerger merger(mesh, size_t(n) / 2 + 8);
  for (std::uint32_t t = 0; t < n; ++t) {
    const unsigned char* rec = bytes + 84 + size_t(t) * 50 + 12;  // skip the stored normal
    std::array<int, 3> tri;
    for (int k = 0; k < 3; ++k) {
      const Vec3 v(readF32le(rec + 12 * k), readF32le(rec + 12 * k + 4), readF32le(rec + 12 * k + 8));
      if (!v.allFinite())
        fail(path, 0, "binary STL triangle " + std::to_string(t) + " has a non-finite coordinate");
      tri[k] = merger.add(v);
    }
    mesh.triangles.push_back(tri);
  }
  return mesh;
}

// Line-oriented text scanning shared by the ASCII STL and OBJ parsers.
class LineScanner {
 public:
  explicit LineScanner(std::string_view text) : text_(text) {}

  // Next line without its terminator (LF, CRLF or lone CR); false at end of input.
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const size_t end = text_.find_first_of("\r\n", pos_);
    const size_t stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(pos_, stop - pos_);
    pos_ = stop;
    if (pos_ < text_.size() && text_[pos_] == '\r') ++pos_;
    if (pos_ < text_.size() && text_[pos_] == '\n') ++pos_;
    ++lineNumber_;
    return true;
  }
  int lineNumber() const { return lineNumber_; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  int lineNumber_ = 0;
};

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\f' || c == '\v'; }

// Splits off the next whitespace-separated token; empty when the line is exhausted.
std::string_view nextToken(std::string_view& s) {
  size_t i = 0;
  while (i < s.size() && isSpace(s[i])) ++i;
  size_t j = i;
  while (j < s.size() && !isSpace(s[j])) ++j;
  const std::string_view token = s.substr(i, j - i);
  s.remove_prefix(j);
  return token;
}

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

// from_chars is locale-independent (strtod is not) and does not allocate.
bool parseDouble(std::string_view token, double& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && ptr == token.data() + token.size();
}

Vec3 parseCoordinates(std::string_view& rest, const std::string& path, int line, const char* what) {
  Vec3 v;
  for (int k = 0; k < 3; ++k) {
    const std::string_view token = nextToken(rest);
    if (token.empty()) fail(path, line, std::string(what) + " has fewer than 3 coordinates");
    if (!parseDouble(token, v[k]))
      fail(path, line, std::string(what) + " has an invalid coordinate '" + std::string(token) + "'");
    if (!std::isfinite(v[k])) fail(path, line, std::string(what) + " has a non-finite coordinate");
  }
  return v;
}

void addFan(TriangleMesh& mesh, const std::vector<int>& polygon) {
  for (size_t k = 1; k + 1 < polygon.size(); ++k) mesh.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
}

// Strict about keywords, so that a damaged binary STL whose header happens to start with "solid" is
// reported instead of being read as a partial mesh.
TriangleMesh parseAsciiStl(const std::string& path, const std::string& data) {
  TriangleMesh mesh;
  VertexMerger merger(mesh, data.size() / 100);
  std::vector<int> polygon;
  int polygonLine = 0;
  auto closePolygon = [&] {
    if (polygon.empty()) return;
    if (polygon.size() < 3) fail(path, polygonLine, "facet has fewer than 3 vertices");
    addFan(mesh, polygon);
    polygon.clear();
  };
  LineScanner lines(data);
  std::string_view line;
  while (lines.next(line)) {
    std::string_view rest = line;
    const std::string_view keyword = nextToken(rest);
    if (keyword.empty()) continue;
    if (equalsIgnoreCase(keyword, "vertex")) {
      if (polygon.empty()) polygonLine = lines.lineNumber();
      polygon.push_back(merger.add(parseCoordinates(rest, path, lines.lineNumber(), "vertex")));
    } else if (equalsIgnoreCase(keyword, "endloop") || equalsIgnoreCase(keyword, "endfacet") ||
               equalsIgnoreCase(keyword, "endsolid") || equalsIgnoreCase(keyword, "facet") ||
               equalsIgnoreCase(keyword, "solid")) {
      closePolygon();
    } else if (!equalsIgnoreCase(keyword, "outer")) {
      // The offending token may be binary garbage; keep the message printable.
      std::string shown(keyword.substr(0, 20));
      for (char& c : shown)
        if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
      fail(path, lines.lineNumber(),
           "not a valid ASCII STL (unexpected '" + shown + "'), nor a binary STL (file size " +
               std::to_string(data.size()) + " does not match 84 + 50 * triangle count)");
    }
  }
  closePolygon();
  return mesh;
}

TriangleMesh parseStl(const std::string& path, const std::string& data) {
  if (isBinaryStlSize(data)) return parseBinaryStl(path, data);
  std::string_view head(data);
  while (!head.empty() && std::isspace(static_cast<unsigned char>(head.front()))) head.remove_prefix(1);
  if (!equalsIgnoreCase(head.substr(0, 5), "solid")) {
    if (data.size() < 84) fail(path, 0, "STL file too short (" + std::to_string(data.size()) + " bytes)");
    const std::uint64_t n = readU32le(reinterpret_cast<const unsigned char*>(data.data()) + 80);
    fail(path, 0,
         "truncated or corrupt binary STL: header declares " + std::to_string(n) + " triangles (" +
             std::to_string(84 + 50 * n) + " bytes) but the file has " + std::to_string(data.size()) + " bytes");
  }
  return parseAsciiStl(path, data);
}

// OBJ index: 1-based, negative counts back from the last vertex defined so far. Only the part before the
// first '/' (the position index) matters here.
int parseObjIndex(std::string_view token, int vertexCount, const std::string& path, int line) {
  const std::string_view position = token.substr(0, token.find('/'));
  long value = 0;
  const auto [ptr, ec] = std::from_chars(position.data(), position.data() + position.size(), value);
  if (position.empty() || ec != std::errc() || ptr != position.data() + position.size())
    fail(path, line, "invalid face index '" + std::string(token) + "'");
  if (value == 0) fail(path, line, "face index 0 (OBJ indices start at 1)");
  if (value < 0) {
    if (-value > vertexCount) fail(path, line, "relative face index " + std::to_string(value) + " before the first vertex");
    return static_cast<int>(vertexCount + value);
  }
  if (value > std::numeric_limits<int>::max()) fail(path, line, "face index out of range");
  return static_cast<int>(value - 1);
}

TriangleMesh parseObj(const std::string& path, const std::string& data) {
  TriangleMesh mesh;
  std::vector<int> polygon;
  // Positive indices may legally point past vertices not yet read only in broken files, but some
  // exporters write faces first; validate them once all vertices are known.
  int maxIndex = -1, maxIndexLine = 0;
  LineScanner lines(data);
  std::string_view line;
  while (lines.next(line)) {
    std::string_view rest = line;
    const std::string_view keyword = nextToken(rest);
    if (keyword == "v") {
      mesh.vertices.push_back(parseCoordinates(rest, path, lines.lineNumber(), "vertex"));
    } else if (keyword == "f") {
      polygon.clear();
      for (std::string_view token = nextToken(rest); !token.empty(); token = nextToken(rest)) {
        const int index = parseObjIndex(token, static_cast<int>(mesh.vertices.size()), path, lines.lineNumber());
        if (index > maxIndex) maxIndex = index, maxIndexLine = lines.lineNumber();
        polygon.push_back(index);
      }
      if (polygon.size() < 3) fail(path, lines.lineNumber(), "face has fewer than 3 vertices");
      addFan(mesh, polygon);
    }
    // Normals, texture coordinates, groups, materials, lines and points carry no collision geometry.
  }
  if (maxIndex >= static_cast<int>(mesh.vertices.size()))
    fail(path, maxIndexLine,
         "face index " + std::to_string(maxIndex + 1) + " exceeds the vertex count " + std::to_string(mesh.vertices.size()));
  return mesh;
}

void collectNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent, TriangleMesh& out) {
  const aiMatrix4x4 transform = parent * node.mTransformation;
  for (unsigned i = 0; i < node.mNumMeshes; ++i) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[i]];
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = transform * mesh.mVertices[v];
      out.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines survive triangulation; they have no area
      out.triangles.push_back({base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                               base + static_cast<int>(face.mIndices[2])});
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) collectNode(scene, *node.mChildren[c], transform, out);
}

TriangleMesh readWithAssimp(const std::string& path) {
  // Opening the file ourselves first gives the same "cannot open" message as for STL and OBJ; assimp's
  // own message for a missing file is vaguer.
  std::fclose(openForReading(path));
  Assimp::Importer importer;
  // COLLADA, assimp 5.x: the root node's transform carries two conversions. <unit meter="..."> is
  // applied (a file authored in centimetres comes out in metres) -- kept, since RViz also shows such
  // files in metres. <up_axis> Z_UP / X_UP is by default rotated into Y_UP; URDF meshes are authored in
  // the link frame whatever up_axis says, so that rotation would tip the part over and is switched off.
  // (RViz reaches the same result by skipping assimp's root transform and rescaling by <unit> itself;
  // SAPIEN and Choreonoid set this same property.)
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (!scene || !scene->mRootNode) fail(path, 0, std::string("cannot read mesh: ") + importer.GetErrorString());
  TriangleMesh mesh;
  collectNode(*scene, *scene->mRootNode, aiMatrix4x4(), mesh);
  for (const Vec3& v : mesh.vertices)
    if (!v.allFinite()) fail(path, 0, "mesh has a non-finite coordinate");
  return mesh;
}

}  // namespace

TriangleMesh readMesh(const std::string& path) {
  const std::string ext = lowerExtension(path);
  TriangleMesh mesh;
  if (ext == "stl") {
    mesh = parseStl(path, readWholeFile(path));
  } else if (ext == "obj") {
    mesh = parseObj(path, readWholeFile(path));
  } else {
    mesh = readWithAssimp(path);
  }
  if (mesh.triangles.empty()) fail(path, 0, "mesh has no triangles");
  return mesh;
}

}  // namespace simplan::geometry
