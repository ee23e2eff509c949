// vtp_writer — a small, independent VTK XML PolyData writer for the tests (not the reader's
// code run backwards): ascii, inline base64, appended base64 or raw; zlib blocks optional.
#pragma once

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace cathlab::vesselio::testing {

struct Line {
  std::vector<Eigen::Vector3d> p;
  std::vector<double> r;
};

enum class Encoding { ascii, inline_base64, appended_base64, appended_raw };

struct WriterOptions {
  Encoding encoding = Encoding::ascii;
  bool compress = false;
  bool header64 = false;          // UInt64 headers
  bool float32 = false;           // points and radii as Float32
  bool separate_header = true;    // base64 header encoded on its own (uncompressed only)
  size_t block_bytes = 64;        // small blocks: several per array
  std::string radius_name = "MaximumInscribedSphereRadius";
};

inline std::string base64(const std::string& in) {
  static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
    for (int k = 3; k >= 0; --k) out += tbl[(v >> (6 * k)) & 63];
  }
  if (i + 1 == in.size()) {
    const uint32_t v = uint8_t(in[i]) << 16;
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8);
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += tbl[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

inline std::string uint_bytes(uint64_t v, bool u64) {
  std::string s(u64 ? 8 : 4, '\0');
  for (size_t i = 0; i < s.size(); ++i) s[i] = static_cast<char>((v >> (8 * i)) & 0xff);
  return s;
}

// the block for one array; returns (header, data) so base64 can encode them apart
inline std::pair<std::string, std::string> block(const std::string& payload, const WriterOptions& o) {
  if (!o.compress) return {uint_bytes(payload.size(), o.header64), payload};
  std::vector<std::string> blocks;
  for (size_t at = 0; at < payload.size(); at += o.block_bytes) {
    const std::string part = payload.substr(at, o.block_bytes);
    uLongf n = compressBound(static_cast<uLong>(part.size()));
    std::string z(n, '\0');
    compress2(reinterpret_cast<Bytef*>(z.data()), &n, reinterpret_cast<const Bytef*>(part.data()),
              static_cast<uLong>(part.size()), 6);
    z.resize(n);
    blocks.push_back(z);
  }
  std::string h = uint_bytes(blocks.size(), o.header64) + uint_bytes(o.block_bytes, o.header64) +
                  uint_bytes(payload.size() % o.block_bytes, o.header64);
  std::string d;
  for (const auto& b : blocks) {
    h += uint_bytes(b.size(), o.header64);
    d += b;
  }
  return {h, d};
}

template <class T>
std::string pack(const std::vector<T>& v) {
  std::string s(v.size() * sizeof(T), '\0');
  std::memcpy(s.data(), v.data(), s.size());
  return s;
}

inline std::string write_vtp(const std::vector<Line>& lines, const WriterOptions& o) {
  std::vector<double> pts, rad;
  std::vector<int64_t> conn, offs;
  for (const Line& l : lines) {
    for (size_t i = 0; i < l.p.size(); ++i) {
      conn.push_back(static_cast<int64_t>(pts.size() / 3));
      pts.insert(pts.end(), {l.p[i].x(), l.p[i].y(), l.p[i].z()});
      rad.push_back(l.r[i]);
    }
    offs.push_back(static_cast<int64_t>(conn.size()));
  }
  const std::string ftype = o.float32 ? "Float32" : "Float64";
  auto fbytes = [&](const std::vector<double>& v) {
    if (!o.float32) return pack(v);
    std::vector<float> f(v.begin(), v.end());
    return pack(f);
  };
  struct Arr {
    std::string name, type, payload, ascii;
    int ncomp;
  };
  auto ascii_of = [](const auto& v) {
    std::ostringstream ss;
    ss.precision(17);
    for (const auto& x : v) ss << x << ' ';
    return ss.str();
  };
  std::vector<Arr> arrays = {{o.radius_name, ftype, fbytes(rad), ascii_of(rad), 1},
                             {"Points", ftype, fbytes(pts), ascii_of(pts), 3},
                             {"connectivity", "Int64", pack(conn), ascii_of(conn), 1},
                             {"offsets", "Int64", pack(offs), ascii_of(offs), 1}};
  std::string appended;
  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\""
    << (o.header64 ? "UInt64" : "UInt32") << "\"" << (o.compress ? " compressor=\"vtkZLibDataCompressor\"" : "")
    << ">\n  <PolyData>\n    <Piece NumberOfPoints=\"" << rad.size() << "\" NumberOfVerts=\"0\" NumberOfLines=\""
    << lines.size() << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  auto emit = [&](const Arr& a) {
    x << "        <DataArray type=\"" << a.type << "\" Name=\"" << a.name << "\" NumberOfComponents=\"" << a.ncomp
      << "\" format=\"";
    const auto [h, d] = block(a.payload, o);
    switch (o.encoding) {
      case Encoding::ascii: x << "ascii\">\n          " << a.ascii << "\n"; break;
      case Encoding::inline_base64:
        x << "binary\">\n          " << (o.compress || o.separate_header ? base64(h) + base64(d) : base64(h + d)) << "\n";
        break;
      case Encoding::appended_base64:
        x << "appended\" offset=\"" << appended.size() << "\">\n";
        appended += o.compress || o.separate_header ? base64(h) + base64(d) : base64(h + d);
        break;
      case Encoding::appended_raw:
        x << "appended\" offset=\"" << appended.size() << "\">\n";
        appended += h + d;
        break;
    }
    x << "        </DataArray>\n";
  };
  x << "      <PointData Scalars=\"" << o.radius_name << "\">\n";
  emit(arrays[0]);
  x << "      </PointData>\n      <Points>\n";
  emit(arrays[1]);
  x << "      </Points>\n      <Lines>\n";
  emit(arrays[2]);
  emit(arrays[3]);
  x << "      </Lines>\n    </Piece>\n  </PolyData>\n";
  if (o.encoding == Encoding::appended_base64 || o.encoding == Encoding::appended_raw)
    x << "  <AppendedData encoding=\"" << (o.encoding == Encoding::appended_raw ? "raw" : "base64") << "\">\n   _"
      << appended << "\n  </AppendedData>\n";
  x << "</VTKFile>\n";
  return x.str();
}

}  // namespace cathlab::vesselio::testing
