// vtp — VTK XML PolyData centreline reader (expat for the XML, zlib for compressed blocks).
//
// Binary layout (VTK file format docs): every binary array is a block
//   uncompressed: [nbytes][data]
//   compressed:   [nblocks][block size][last block size][csize_1 .. csize_n][zlib blocks]
// with header integers of header_type (UInt32 default, UInt64). In base64 the header and the
// data may be encoded together or as two separate base64 runs (VTK encodes the header of
// compressed blocks separately); the padding at the header's end tells them apart.
#include "cathlab/vesselio/vtp.hpp"

#include <expat.h>
#include <zlib.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "cathlab/vessel/error.hpp"

namespace cathlab::vesselio {

namespace {

using vessel::Error;

struct ArrayInfo {
  std::string section;  // enclosing element: Points, PointData, Lines, ...
  std::string name, type, format = "ascii";
  int ncomp = 1;
  long long offset = -1;
  std::string text;
  long line = 0;
};

struct State {
  std::string source;
  std::vector<std::string> stack;
  std::vector<ArrayInfo> arrays;
  int current = -1;
  std::string file_type, byte_order = "LittleEndian", header_type = "UInt32", compressor;
  long long npoints = -1, nlines = -1;
  int npieces = 0;
  bool in_appended = false;
  std::string appended_encoding, appended_text;
  std::string error;
  XML_Parser parser = nullptr;
};

const char* attr(const XML_Char** atts, const char* key) {
  for (int i = 0; atts[i]; i += 2)
    if (std::strcmp(atts[i], key) == 0) return atts[i + 1];
  return nullptr;
}

long long to_int(const char* s, bool* ok) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s, &end, 10);
  *ok = end != s && *end == '\0' && errno == 0;
  return v;
}

void XMLCALL on_start(void* ud, const XML_Char* el, const XML_Char** atts) {
  State& st = *static_cast<State*>(ud);
  if (!st.error.empty()) return;
  const long line = static_cast<long>(XML_GetCurrentLineNumber(st.parser));
  const std::string e = el;
  auto bad = [&](const std::string& m) {
    st.error = "line " + std::to_string(line) + ": <" + e + ">: " + m;
    XML_StopParser(st.parser, XML_FALSE);
  };
  if (e == "VTKFile") {
    if (const char* t = attr(atts, "type")) st.file_type = t;
    if (const char* b = attr(atts, "byte_order")) st.byte_order = b;
    if (const char* h = attr(atts, "header_type")) st.header_type = h;
    if (const char* c = attr(atts, "compressor")) st.compressor = c;
  } else if (e == "Piece") {
    ++st.npieces;
    bool ok = true;
    if (const char* n = attr(atts, "NumberOfPoints")) st.npoints = to_int(n, &ok);
    if (!ok) return bad("NumberOfPoints is not an integer");
    if (const char* n = attr(atts, "NumberOfLines")) st.nlines = to_int(n, &ok);
    if (!ok) return bad("NumberOfLines is not an integer");
  } else if (e == "DataArray") {
    ArrayInfo a;
    a.section = st.stack.empty() ? "" : st.stack.back();
    a.line = line;
    if (const char* v = attr(atts, "Name")) a.name = v;
    if (const char* v = attr(atts, "type")) a.type = v;
    if (const char* v = attr(atts, "format")) a.format = v;
    bool ok = true;
    if (const char* v = attr(atts, "NumberOfComponents")) a.ncomp = static_cast<int>(to_int(v, &ok));
    if (!ok || a.ncomp < 1) return bad("NumberOfComponents must be a positive integer");
    if (const char* v = attr(atts, "offset")) a.offset = to_int(v, &ok);
    if (!ok || (a.format == "appended" && a.offset < 0)) return bad("appended array needs a non-negative offset");
    st.arrays.push_back(a);
    st.current = static_cast<int>(st.arrays.size()) - 1;
  } else if (e == "AppendedData") {
    st.in_appended = true;
    if (const char* v = attr(atts, "encoding")) st.appended_encoding = v;
  }
  st.stack.push_back(e);
}

void XMLCALL on_end(void* ud, const XML_Char* el) {
  State& st = *static_cast<State*>(ud);
  if (std::strcmp(el, "DataArray") == 0) st.current = -1;
  if (std::strcmp(el, "AppendedData") == 0) st.in_appended = false;
  if (!st.stack.empty()) st.stack.pop_back();
}

void XMLCALL on_text(void* ud, const XML_Char* s, int len) {
  State& st = *static_cast<State*>(ud);
  if (st.current >= 0) st.arrays[st.current].text.append(s, static_cast<size_t>(len));
  else if (st.in_appended) st.appended_text.append(s, static_cast<size_t>(len));
}

std::string strip_ws(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s)
    if (!std::isspace(static_cast<unsigned char>(c))) out.push_back(c);
  return out;
}

int b64_value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

// decode base64 characters [pos, pos + n) (n a multiple of 4)
std::string b64_decode(std::string_view s, size_t pos, size_t n, const std::string& what) {
  if (pos + n > s.size() || n % 4 != 0) throw Error(what + ": base64 data ends early");
  std::string out;
  out.reserve(n / 4 * 3);
  for (size_t i = pos; i < pos + n; i += 4) {
    int v[4];
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = s[i + k];
      if (c == '=') {
        v[k] = 0;
        ++pad;
      } else {
        v[k] = b64_value(c);
        if (v[k] < 0 || pad) throw Error(what + ": invalid base64 character");
      }
    }
    const unsigned w = (unsigned(v[0]) << 18) | (unsigned(v[1]) << 12) | (unsigned(v[2]) << 6) | unsigned(v[3]);
    out.push_back(static_cast<char>((w >> 16) & 0xff));
    if (pad < 2) out.push_back(static_cast<char>((w >> 8) & 0xff));
    if (pad < 1) out.push_back(static_cast<char>(w & 0xff));
  }
  return out;
}

size_t b64_len(size_t bytes) { return (bytes + 2) / 3 * 4; }

struct Layout {
  size_t hs = 4;        // header integer size
  bool swap = false;    // big-endian file
  bool compressed = false;
};

uint64_t read_uint(const char* p, const Layout& L) {
  unsigned char b[8];
  std::memcpy(b, p, L.hs);
  uint64_t v = 0;
  for (size_t i = 0; i < L.hs; ++i) {
    const size_t k = L.swap ? i : L.hs - 1 - i;
    v = (v << 8) | b[k];
  }
  return v;
}

std::string inflate_blocks(const std::string& header, std::string_view blocks, const Layout& L, const std::string& what) {
  const uint64_t nb = read_uint(header.data(), L);
  const uint64_t bs = read_uint(header.data() + L.hs, L);
  const uint64_t lbs = read_uint(header.data() + 2 * L.hs, L);
  std::string out;
  size_t pos = 0;
  for (uint64_t b = 0; b < nb; ++b) {
    const uint64_t cs = read_uint(header.data() + (3 + b) * L.hs, L);
    const uint64_t us = (b + 1 == nb && lbs != 0) ? lbs : bs;
    if (cs > blocks.size() - pos) throw Error(what + ": compressed block " + std::to_string(b) + " ends early");
    // zlib expands at most ~1032:1; anything beyond is a corrupt header, not data
    if (us > 1032 * cs + 64 || us > (uint64_t(1) << 31))
      throw Error(what + ": block " + std::to_string(b) + " claims an implausible size");
    std::string buf(us, '\0');
    uLongf dlen = static_cast<uLongf>(us);
    const int rc = uncompress(reinterpret_cast<Bytef*>(buf.data()), &dlen,
                              reinterpret_cast<const Bytef*>(blocks.data() + pos), static_cast<uLong>(cs));
    if (rc != Z_OK || dlen != us) throw Error(what + ": zlib block " + std::to_string(b) + " is corrupt");
    out += buf;
    pos += cs;
  }
  return out;
}

// one binary block from raw bytes at off
std::string raw_block(std::string_view data, size_t off, const Layout& L, const std::string& what) {
  if (off + L.hs > data.size()) throw Error(what + ": offset beyond the appended data");
  const uint64_t h0 = read_uint(data.data() + off, L);
  if (!L.compressed) {
    if (h0 > data.size() - off - L.hs) throw Error(what + ": array ends beyond the appended data");
    return std::string(data.substr(off + L.hs, h0));
  }
  if (h0 > data.size()) throw Error(what + ": implausible block count");
  const size_t hbytes = (3 + h0) * L.hs;
  if (hbytes > data.size() - off) throw Error(what + ": compression header ends early");
  const std::string header(data.substr(off, hbytes));
  return inflate_blocks(header, data.substr(off + hbytes), L, what);
}

// one binary block from base64 characters at off
std::string b64_block(std::string_view s, size_t off, const Layout& L, const std::string& what) {
  if (!L.compressed) {
    const size_t hc = b64_len(L.hs);
    const std::string h = b64_decode(s, off, hc, what);
    // b64_decode stops at the end of the data: a short header must not be read past its end
    if (h.size() < L.hs) throw Error(what + ": truncated array header");
    const uint64_t n = read_uint(h.data(), L);
    if (n > s.size()) throw Error(what + ": array longer than the data");
    if (hc >= 1 && off + hc <= s.size() && s[off + hc - 1] == '=') {
      // header encoded on its own
      return b64_decode(s, off + hc, b64_len(n), what).substr(0, n);
    }
    return b64_decode(s, off, b64_len(L.hs + n), what).substr(L.hs, n);
  }
  const std::string h3 = b64_decode(s, off, b64_len(3 * L.hs), what);
  if (h3.size() < 3 * L.hs) throw Error(what + ": truncated compression header");
  const uint64_t nb = read_uint(h3.data(), L);
  if (nb > s.size()) throw Error(what + ": implausible block count");
  const size_t hbytes = (3 + nb) * L.hs;
  const size_t hc = b64_len(hbytes);
  const std::string header = b64_decode(s, off, hc, what).substr(0, hbytes);
  if (header.size() < hbytes) throw Error(what + ": truncated compression header");
  uint64_t total = 0;
  for (uint64_t b = 0; b < nb; ++b) total += read_uint(header.data() + (3 + b) * L.hs, L);
  if (total > s.size()) throw Error(what + ": compressed sizes exceed the data");
  if (hbytes % 3 == 0 || s[off + hc - 1] == '=') {
    const std::string blocks = b64_decode(s, off + hc, std::min(b64_len(total), s.size() - std::min(s.size(), off + hc)), what);
    return inflate_blocks(header, blocks, L, what);
  }
  const std::string all = b64_decode(s, off, b64_len(hbytes + total), what);
  return inflate_blocks(header, std::string_view(all).substr(hbytes), L, what);
}

size_t type_size(const std::string& t) {
  if (t == "Int8" || t == "UInt8") return 1;
  if (t == "Int16" || t == "UInt16") return 2;
  if (t == "Int32" || t == "UInt32" || t == "Float32") return 4;
  if (t == "Int64" || t == "UInt64" || t == "Float64") return 8;
  return 0;
}

std::vector<double> to_doubles(const std::string& bytes, const std::string& t, bool swap, const std::string& what) {
  const size_t sz = type_size(t);
  if (bytes.size() % sz != 0) throw Error(what + ": byte count is not a multiple of the " + t + " size");
  std::vector<double> out(bytes.size() / sz);
  for (size_t i = 0; i < out.size(); ++i) {
    unsigned char b[8];
    std::memcpy(b, bytes.data() + i * sz, sz);
    if (swap)
      for (size_t k = 0; k < sz / 2; ++k) std::swap(b[k], b[sz - 1 - k]);
    // host is little endian (x86, arm)
    if (t == "Float64") { double v; std::memcpy(&v, b, 8); out[i] = v; }
    else if (t == "Float32") { float v; std::memcpy(&v, b, 4); out[i] = v; }
    else if (t == "Int64") { int64_t v; std::memcpy(&v, b, 8); out[i] = static_cast<double>(v); }
    else if (t == "UInt64") { uint64_t v; std::memcpy(&v, b, 8); out[i] = static_cast<double>(v); }
    else if (t == "Int32") { int32_t v; std::memcpy(&v, b, 4); out[i] = v; }
    else if (t == "UInt32") { uint32_t v; std::memcpy(&v, b, 4); out[i] = v; }
    else if (t == "Int16") { int16_t v; std::memcpy(&v, b, 2); out[i] = v; }
    else if (t == "UInt16") { uint16_t v; std::memcpy(&v, b, 2); out[i] = v; }
    else if (t == "Int8") { int8_t v; std::memcpy(&v, b, 1); out[i] = v; }
    else { uint8_t v; std::memcpy(&v, b, 1); out[i] = v; }
    // inf / NaN in a centreline or radius would travel on into the tree as NaN geometry
    if (!std::isfinite(out[i])) throw Error(what + ": value " + std::to_string(i) + " is not finite");
  }
  return out;
}

std::vector<double> parse_ascii(const std::string& text, const std::string& what) {
  std::vector<double> out;
  const char* p = text.c_str();
  for (;;) {
    while (*p && std::isspace(static_cast<unsigned char>(*p))) ++p;
    if (!*p) break;
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p) throw Error(what + ": '" + std::string(p, std::min<size_t>(12, std::strlen(p))) + "' is not a number");
    if (!std::isfinite(v)) throw Error(what + ": value " + std::to_string(out.size()) + " is not finite");
    out.push_back(v);
    p = end;
  }
  return out;
}

}  // namespace

VtpCentrelines parse_vtp(std::string_view bytes, const std::string& radius_array, const std::string& source) {
  State st;
  st.source = source;
  // raw appended data is not XML: cut it out before expat sees the file
  std::string xml(bytes);
  std::string raw;
  bool have_raw = false;
  if (const size_t at = xml.find("<AppendedData"); at != std::string::npos) {
    const size_t gt = xml.find('>', at);
    const std::string tag = gt == std::string::npos ? "" : xml.substr(at, gt - at);
    if (tag.find("\"raw\"") != std::string::npos) {
      const size_t us = xml.find('_', gt);
      const size_t close = xml.rfind("</AppendedData>");
      if (us == std::string::npos || close == std::string::npos || close < us)
        throw Error(source + ": <AppendedData> (raw): missing '_' marker or closing tag");
      raw = xml.substr(us + 1, close - us - 1);
      xml = xml.substr(0, us) + xml.substr(close);
      have_raw = true;
    }
  }

  XML_Parser p = XML_ParserCreate(nullptr);
  st.parser = p;
  XML_SetUserData(p, &st);
  XML_SetElementHandler(p, on_start, on_end);
  XML_SetCharacterDataHandler(p, on_text);
  const XML_Status ok = XML_Parse(p, xml.data(), static_cast<int>(xml.size()), XML_TRUE);
  if (ok != XML_STATUS_OK && st.error.empty()) {
    const std::string msg = source + ":" + std::to_string(XML_GetCurrentLineNumber(p)) + ":" +
                            std::to_string(XML_GetCurrentColumnNumber(p)) + ": XML error: " +
                            XML_ErrorString(XML_GetErrorCode(p));
    XML_ParserFree(p);
    throw Error(msg);
  }
  XML_ParserFree(p);
  if (!st.error.empty()) throw Error(source + ": " + st.error);

  if (st.file_type != "PolyData") throw Error(source + ": <VTKFile type=\"" + st.file_type + "\">: expected PolyData");
  if (st.npieces != 1) throw Error(source + ": expected exactly one <Piece>, found " + std::to_string(st.npieces));
  if (st.npoints < 0) throw Error(source + ": <Piece>: NumberOfPoints missing");
  Layout L;
  if (st.header_type == "UInt64") L.hs = 8;
  else if (st.header_type != "UInt32") throw Error(source + ": <VTKFile header_type=\"" + st.header_type + "\">: unsupported");
  if (st.byte_order == "BigEndian") L.swap = true;
  else if (st.byte_order != "LittleEndian") throw Error(source + ": <VTKFile byte_order=\"" + st.byte_order + "\">: unsupported");
  if (!st.compressor.empty()) {
    if (st.compressor != "vtkZLibDataCompressor")
      throw Error(source + ": <VTKFile compressor=\"" + st.compressor + "\">: only vtkZLibDataCompressor is supported");
    L.compressed = true;
  }
  std::string appended;
  if (!have_raw) {
    appended = strip_ws(st.appended_text);
    if (!appended.empty() && appended[0] == '_') appended.erase(0, 1);
    if (!st.appended_encoding.empty() && st.appended_encoding != "base64")
      throw Error(source + ": <AppendedData encoding=\"" + st.appended_encoding + "\">: unsupported");
  }

  auto decode = [&](const ArrayInfo& a) {
    const std::string what = source + ": line " + std::to_string(a.line) + ": <DataArray Name=\"" + a.name + "\">";
    if (a.format == "ascii") return parse_ascii(a.text, what);
    if (type_size(a.type) == 0) throw Error(what + ": type \"" + a.type + "\" unsupported");
    std::string payload;
    if (a.format == "binary") payload = b64_block(strip_ws(a.text), 0, L, what);
    else if (a.format == "appended")
      payload = have_raw ? raw_block(raw, static_cast<size_t>(a.offset), L, what)
                         : b64_block(appended, static_cast<size_t>(a.offset), L, what);
    else throw Error(what + ": format \"" + a.format + "\" unsupported");
    return to_doubles(payload, a.type, L.swap, what);
  };
  auto find = [&](const std::string& section, const std::string& name) -> const ArrayInfo* {
    for (const ArrayInfo& a : st.arrays)
      if (a.section == section && (name.empty() || a.name == name)) return &a;
    return nullptr;
  };

  VtpCentrelines out;
  for (const ArrayInfo& a : st.arrays)
    if (a.section == "PointData") out.point_arrays.push_back(a.name);
  const ArrayInfo* pts = find("Points", "");
  if (!pts) throw Error(source + ": <Points> has no <DataArray>");
  const ArrayInfo* rad = find("PointData", radius_array);
  if (!rad) {
    std::string names;
    for (const auto& n : out.point_arrays) names += " " + n;
    throw Error(source + ": <PointData>: no array named '" + radius_array + "' (found:" + (names.empty() ? " none" : names) + ")");
  }
  const ArrayInfo* conn = find("Lines", "connectivity");
  const ArrayInfo* offs = find("Lines", "offsets");
  if (!conn || !offs) throw Error(source + ": <Lines> needs 'connectivity' and 'offsets' arrays");

  const std::vector<double> P = decode(*pts), R = decode(*rad), C = decode(*conn), O = decode(*offs);
  const auto np = static_cast<size_t>(st.npoints);
  if (pts->ncomp != 3 || P.size() != 3 * np)
    throw Error(source + ": line " + std::to_string(pts->line) + ": <Points>: expected " + std::to_string(3 * np) +
                " values (3 per point), got " + std::to_string(P.size()));
  if (R.size() != np * static_cast<size_t>(rad->ncomp) || rad->ncomp != 1)
    throw Error(source + ": line " + std::to_string(rad->line) + ": '" + radius_array + "': expected " +
                std::to_string(np) + " values, got " + std::to_string(R.size()));
  if (st.nlines >= 0 && O.size() != static_cast<size_t>(st.nlines))
    throw Error(source + ": <Lines> offsets: " + std::to_string(O.size()) + " entries for NumberOfLines=" +
                std::to_string(st.nlines));
  size_t begin = 0;
  for (size_t k = 0; k < O.size(); ++k) {
    const double end_d = O[k];
    if (!(end_d >= static_cast<double>(begin)) || end_d > static_cast<double>(C.size()))
      throw Error(source + ": <Lines> offsets[" + std::to_string(k) + "] = " + std::to_string(end_d) +
                  " is out of order or beyond the connectivity");
    const size_t end = static_cast<size_t>(end_d);
    Polyline pl;
    for (size_t i = begin; i < end; ++i) {
      const double id = C[i];
      if (!(id >= 0 && id < static_cast<double>(np)))
        throw Error(source + ": <Lines> connectivity[" + std::to_string(i) + "] = " + std::to_string(id) +
                    " is not a point index");
      const size_t j = static_cast<size_t>(id);
      pl.points.emplace_back(P[3 * j], P[3 * j + 1], P[3 * j + 2]);
      pl.radii.push_back(R[j]);
    }
    out.lines.push_back(std::move(pl));
    begin = end;
  }
  if (begin != C.size()) throw Error(source + ": <Lines> connectivity has entries beyond the last offset");
  return out;
}

VtpCentrelines read_vtp(const std::filesystem::path& path, const std::string& radius_array) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(path.string() + ": cannot open");
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_vtp(ss.str(), radius_array, path.string());
}

}  // namespace cathlab::vesselio
