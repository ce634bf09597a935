#include "geometry/opencv_calibration.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "config/toml_reader.h"

namespace deckhand {
namespace {

// One top-level entry we care about, whatever the syntax.
struct Entry {
  int line = 0;
  bool matrix = false;
  std::string scalar;
  int rows = -1, cols = -1;
  std::string dt;
  std::vector<double> data;
  std::vector<int> data_lines;  // line of each data element (for messages)
};

const char* const kWanted[] = {"camera_matrix", "distortion_coefficients", "image_width",
                               "image_height"};

bool wanted(std::string_view key) {
  for (const char* k : kWanted) {
    if (key == k) {
      return true;
    }
  }
  return false;
}

[[noreturn]] void fail(const std::string& source, int line, const std::string& what) {
  throw ConfigError(source + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

std::string unquote(std::string_view s) {
  s = trim(s);
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) {
    s = s.substr(1, s.size() - 2);
  }
  return std::string(s);
}

double parse_number(std::string_view token, const std::string& source, int line,
                    const std::string& what) {
  const std::string s(trim(token));
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) {
    fail(source, line, what + ": '" + s + "' is not a finite number");
  }
  return v;
}

int parse_int(std::string_view token, const std::string& source, int line,
              const std::string& what) {
  const double v = parse_number(token, source, line, what);
  if (v != std::floor(v) || v < 0 || v > 1e6) {
    fail(source, line, what + ": '" + std::string(trim(token)) + "' is not a count");
  }
  return static_cast<int>(v);
}

// Adds the numbers of a whitespace/comma separated list to e.data.
void add_numbers(std::string_view text, int line, Entry& e, const std::string& source,
                 const std::string& key) {
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == ',' ||
                               text[i] == '\r' || text[i] == '\n')) {
      if (text[i] == '\n') {
        ++line;
      }
      ++i;
    }
    std::size_t j = i;
    while (j < text.size() && text[j] != ' ' && text[j] != '\t' && text[j] != ',' &&
           text[j] != '\r' && text[j] != '\n') {
      ++j;
    }
    if (j > i) {
      e.data.push_back(parse_number(text.substr(i, j - i), source, line, key + " data"));
      e.data_lines.push_back(line);
    }
    i = j;
  }
}

// ---- YAML ------------------------------------------------------------------------------------

struct Line {
  int number;
  int indent;
  std::string_view text;  // without the indent
};

std::vector<Line> split_lines(std::string_view text) {
  std::vector<Line> out;
  int n = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    std::string_view l = text.substr(pos, nl == std::string_view::npos ? text.npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++n;
    int indent = 0;
    while (!l.empty() && (l.front() == ' ' || l.front() == '\t')) {
      l.remove_prefix(1);
      ++indent;
    }
    l = trim(l);
    if (l.empty() || l.front() == '#') {
      continue;
    }
    out.push_back({n, indent, l});
  }
  return out;
}

// Balance of [ ] and { } outside quotes.
int bracket_balance(std::string_view s) {
  int depth = 0;
  char quote = 0;
  for (char c : s) {
    if (quote != 0) {
      quote = c == quote ? 0 : quote;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return depth;
}

std::map<std::string, Entry> parse_yaml(std::string_view text, const std::string& source) {
  const std::vector<Line> lines = split_lines(text);
  std::map<std::string, Entry> out;
  std::size_t i = 0;
  // Consumes a flow collection starting in `first` (and continuing on the following lines)
  // and returns its text between the outer brackets.
  const auto flow = [&](std::string_view first, int line_no) {
    std::string s(first);
    int depth = bracket_balance(first);
    while (depth > 0) {
      if (i >= lines.size()) {
        fail(source, line_no, "unterminated '[' or '{'");
      }
      s += "\n";
      s += lines[i].text;
      depth += bracket_balance(lines[i].text);
      ++i;
    }
    return s;
  };
  while (i < lines.size()) {
    const Line l = lines[i++];
    if (l.text.rfind("%YAML", 0) == 0 || l.text == "---" || l.text == "...") {
      continue;
    }
    if (l.indent != 0) {
      fail(source, l.number, "unexpected indentation (not inside an entry)");
    }
    const std::size_t colon = l.text.find(':');
    if (colon == std::string_view::npos) {
      fail(source, l.number, "expected 'key: value', found '" + std::string(l.text) + "'");
    }
    const std::string key(trim(l.text.substr(0, colon)));
    std::string_view rest = trim(l.text.substr(colon + 1));
    const bool keep = wanted(key);
    if (keep && out.count(key) != 0) {
      fail(source, l.number, key + " appears twice");
    }
    Entry e;
    e.line = l.number;
    if (rest.rfind("!!", 0) == 0) {
      const std::string_view tag = rest.substr(0, rest.find(' '));
      rest = trim(rest.substr(tag.size()));
      e.matrix = tag == "!!opencv-matrix";
      // The tagged node's body: the indented lines that follow (a flow map may follow instead).
      if (!rest.empty() && rest.front() == '{') {
        flow(rest, l.number);
        if (keep) {
          fail(source, l.number, key + ": flow-style matrices are not supported");
        }
        continue;
      }
      while (i < lines.size() && lines[i].indent > 0) {
        const Line m = lines[i++];
        const std::size_t c = m.text.find(':');
        if (c == std::string_view::npos) {
          if (bracket_balance(m.text) > 0) {
            flow(m.text, m.number);
          }
          continue;
        }
        const std::string sub(trim(m.text.substr(0, c)));
        std::string_view v = trim(m.text.substr(c + 1));
        if (!v.empty() && (v.front() == '[' || v.front() == '{')) {
          const std::string body = flow(v, m.number);
          if (keep && e.matrix && sub == "data") {
            const std::size_t a = body.find('['), b = body.rfind(']');
            add_numbers(std::string_view(body).substr(a + 1, b - a - 1), m.number, e, source, key);
          }
          continue;
        }
        if (!keep || !e.matrix) {
          continue;
        }
        if (sub == "rows") {
          e.rows = parse_int(v, source, m.number, key + ".rows");
        } else if (sub == "cols") {
          e.cols = parse_int(v, source, m.number, key + ".cols");
        } else if (sub == "dt") {
          e.dt = unquote(v);
        }
      }
      if (keep && !e.matrix) {
        fail(source, l.number, key + ": expected an !!opencv-matrix, found " + std::string(tag));
      }
    } else if (!rest.empty() && (rest.front() == '[' || rest.front() == '{')) {
      flow(rest, l.number);
      if (keep) {
        fail(source, l.number, key + ": expected a matrix or a number, found a sequence or map");
      }
      continue;
    } else if (rest.empty()) {
      // A nested block (map or "- " sequence): skip its lines.
      while (i < lines.size() && lines[i].indent > 0) {
        const Line m = lines[i++];
        if (bracket_balance(m.text) > 0) {
          flow(m.text, m.number);
        }
      }
      if (keep) {
        fail(source, l.number, key + ": empty value");
      }
      continue;
    } else {
      e.scalar = unquote(rest);
    }
    if (keep) {
      out[key] = std::move(e);
    }
  }
  return out;
}

// ---- XML -------------------------------------------------------------------------------------

class XmlReader {
 public:
  XmlReader(std::string_view text, const std::string& source) : t_(text), source_(source) {}

  int line_at(std::size_t pos) const {
    int n = 1;
    for (std::size_t i = 0; i < pos && i < t_.size(); ++i) {
      n += t_[i] == '\n';
    }
    return n;
  }
  [[noreturn]] void error(std::size_t pos, const std::string& what) const {
    fail(source_, line_at(pos), what);
  }

  // Skips blanks, comments, the XML declaration and processing instructions.
  void skip_misc() {
    for (;;) {
      while (p_ < t_.size() && std::isspace(static_cast<unsigned char>(t_[p_]))) {
        ++p_;
      }
      if (t_.compare(p_, 4, "<!--") == 0) {
        const std::size_t e = t_.find("-->", p_);
        if (e == std::string_view::npos) {
          error(p_, "unterminated comment");
        }
        p_ = e + 3;
      } else if (t_.compare(p_, 2, "<?") == 0) {
        const std::size_t e = t_.find("?>", p_);
        if (e == std::string_view::npos) {
          error(p_, "unterminated '<?'");
        }
        p_ = e + 2;
      } else {
        return;
      }
    }
  }

  struct Element {
    std::string name;
    std::string type_id;
    std::size_t start = 0;          // offset of '<'
    std::size_t content_begin = 0;  // after '>'
    std::size_t content_end = 0;    // at "</"
    bool empty = false;
  };

  // Reads the element at p_ (after skip_misc), leaves p_ after its end tag.
  Element element() {
    Element e;
    e.start = p_;
    if (p_ >= t_.size() || t_[p_] != '<') {
      error(p_, "expected an element");
    }
    std::size_t i = p_ + 1;
    while (i < t_.size() && !std::isspace(static_cast<unsigned char>(t_[i])) && t_[i] != '>' &&
           t_[i] != '/') {
      ++i;
    }
    e.name = std::string(t_.substr(p_ + 1, i - p_ - 1));
    const std::size_t close = t_.find('>', i);
    if (close == std::string_view::npos) {
      error(p_, "unterminated tag <" + e.name);
    }
    const std::string_view attrs = t_.substr(i, close - i);
    const std::size_t ti = attrs.find("type_id=");
    if (ti != std::string_view::npos && ti + 9 < attrs.size()) {
      const char q = attrs[ti + 8];
      const std::size_t end = attrs.find(q, ti + 9);
      e.type_id = std::string(attrs.substr(ti + 9, end - ti - 9));
    }
    if (close > 0 && t_[close - 1] == '/') {
      e.empty = true;
      e.content_begin = e.content_end = close + 1;
      p_ = close + 1;
      return e;
    }
    e.content_begin = close + 1;
    // Find the matching end tag, counting nested elements of the same name.
    std::size_t q = e.content_begin;
    int depth = 1;
    const std::string open = "<" + e.name, end_tag = "</" + e.name;
    while (depth > 0) {
      const std::size_t next = t_.find('<', q);
      if (next == std::string_view::npos) {
        error(e.start, "<" + e.name + "> is never closed");
      }
      if (t_.compare(next, 4, "<!--") == 0) {
        const std::size_t ce = t_.find("-->", next);
        q = ce == std::string_view::npos ? t_.size() : ce + 3;
        continue;
      }
      const std::size_t gt = t_.find('>', next);
      const std::string_view tag = t_.substr(next, gt - next);
      const auto is_name = [&](std::string_view pre) {
        if (tag.compare(0, pre.size(), pre) != 0) {
          return false;
        }
        const char c = tag.size() > pre.size() ? tag[pre.size()] : '>';
        return c == '>' || c == '/' || std::isspace(static_cast<unsigned char>(c));
      };
      if (is_name(end_tag)) {
        if (--depth == 0) {
          e.content_end = next;
          p_ = gt + 1;
          return e;
        }
      } else if (is_name(open) && !(gt > 0 && t_[gt - 1] == '/')) {
        ++depth;
      }
      q = gt + 1;
    }
    return e;
  }

  std::string_view content(const Element& e) const {
    return t_.substr(e.content_begin, e.content_end - e.content_begin);
  }
  std::size_t pos() const { return p_; }
  void seek(std::size_t p) { p_ = p; }
  bool at_end_tag() const { return t_.compare(p_, 2, "</") == 0; }

 private:
  std::string_view t_;
  const std::string& source_;
  std::size_t p_ = 0;
};

std::map<std::string, Entry> parse_xml(std::string_view text, const std::string& source) {
  XmlReader x(text, source);
  x.skip_misc();
  const XmlReader::Element root = x.element();
  if (root.name != "opencv_storage") {
    x.error(root.start, "expected <opencv_storage>, found <" + root.name + ">");
  }
  std::map<std::string, Entry> out;
  x.seek(root.content_begin);
  for (;;) {
    x.skip_misc();
    if (x.pos() >= root.content_end || x.at_end_tag()) {
      break;
    }
    const XmlReader::Element e = x.element();
    if (!wanted(e.name)) {
      continue;
    }
    if (out.count(e.name) != 0) {
      x.error(e.start, e.name + " appears twice");
    }
    Entry entry;
    entry.line = x.line_at(e.start);
    if (e.type_id == "opencv-matrix") {
      entry.matrix = true;
      const std::size_t after = x.pos();
      x.seek(e.content_begin);
      for (;;) {
        x.skip_misc();
        if (x.pos() >= e.content_end || x.at_end_tag()) {
          break;
        }
        const XmlReader::Element c = x.element();
        const std::string_view body = x.content(c);
        const int line = x.line_at(c.content_begin);
        if (c.name == "rows") {
          entry.rows = parse_int(body, source, line, e.name + ".rows");
        } else if (c.name == "cols") {
          entry.cols = parse_int(body, source, line, e.name + ".cols");
        } else if (c.name == "dt") {
          entry.dt = unquote(body);
        } else if (c.name == "data") {
          add_numbers(body, line, entry, source, e.name);
        }
      }
      x.seek(after);
    } else if (!e.type_id.empty()) {
      x.error(e.start,
              e.name + ": expected type_id=\"opencv-matrix\", found \"" + e.type_id + "\"");
    } else {
      entry.scalar = unquote(x.content(e));
    }
    out[e.name] = std::move(entry);
  }
  return out;
}

// ---- common ----------------------------------------------------------------------------------

const Entry& need(const std::map<std::string, Entry>& m, const std::string& key,
                  const std::string& source) {
  const auto it = m.find(key);
  if (it == m.end()) {
    fail(source, 0,
         key +
             " missing (OpenCV calibration files carry camera_matrix, "
             "distortion_coefficients, image_width and image_height)");
  }
  return it->second;
}

void check_matrix(const Entry& e, const std::string& key, const std::string& source) {
  if (!e.matrix) {
    fail(source, e.line, key + ": expected a matrix");
  }
  if (e.rows < 0 || e.cols < 0) {
    fail(source, e.line, key + ": rows or cols missing");
  }
  if (static_cast<std::size_t>(e.rows) * static_cast<std::size_t>(e.cols) != e.data.size()) {
    fail(source, e.line,
         key + ": " + std::to_string(e.rows) + "x" + std::to_string(e.cols) + " matrix has " +
             std::to_string(e.data.size()) + " data values");
  }
  if (!e.dt.empty() && e.dt != "d" && e.dt != "f") {
    fail(source, e.line, key + ": element type '" + e.dt + "' (expected d or f)");
  }
}

}  // namespace

OpenCvCalibration parse_opencv_calibration(std::string_view text, const std::string& source) {
  std::size_t first = 0;
  while (first < text.size() && std::isspace(static_cast<unsigned char>(text[first]))) {
    ++first;
  }
  const bool xml = first < text.size() && text[first] == '<';
  const auto m = xml ? parse_xml(text, source) : parse_yaml(text, source);

  OpenCvCalibration c;
  c.source = source;
  const Entry& w = need(m, "image_width", source);
  const Entry& h = need(m, "image_height", source);
  if (w.matrix || h.matrix) {
    fail(source, w.matrix ? w.line : h.line, "image_width/image_height must be numbers");
  }
  c.width = parse_int(w.scalar, source, w.line, "image_width");
  c.height = parse_int(h.scalar, source, h.line, "image_height");
  if (c.width < 16 || c.height < 16 || c.width > 16384 || c.height > 16384) {
    fail(source, w.line,
         "image size " + std::to_string(c.width) + "x" + std::to_string(c.height) +
             " outside 16..16384");
  }

  const Entry& k = need(m, "camera_matrix", source);
  check_matrix(k, "camera_matrix", source);
  if (k.rows != 3 || k.cols != 3) {
    fail(source, k.line, "camera_matrix must be 3x3");
  }
  const auto& K = k.data;
  if (K[1] != 0.0) {
    fail(source, k.data_lines[1],
         "camera_matrix has skew " + std::to_string(K[1]) + "; SPEC §2's pinhole model has none");
  }
  if (K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0) {
    fail(source, k.data_lines[3], "camera_matrix is not of the form [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  if (!(K[0] > 0) || !(K[4] > 0)) {
    fail(source, k.data_lines[0], "camera_matrix: fx and fy must be positive");
  }
  c.intrinsics = {K[0], K[4], K[2], K[5]};

  const Entry& d = need(m, "distortion_coefficients", source);
  check_matrix(d, "distortion_coefficients", source);
  if (d.rows != 1 && d.cols != 1) {
    fail(source, d.line, "distortion_coefficients must be a row or column vector");
  }
  const std::size_t n = d.data.size();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    fail(source, d.line,
         "distortion_coefficients has " + std::to_string(n) +
             " values (OpenCV writes 4, 5, 8, "
             "12 or 14)");
  }
  for (std::size_t i = 5; i < n; ++i) {
    if (d.data[i] != 0.0) {
      fail(source, d.data_lines[i],
           "distortion coefficient " + std::to_string(i) + " (" +
               (i < 8    ? "rational k4..k6"
                : i < 12 ? "thin prism s1..s4"
                         : "tilt tx, ty") +
               ") is non-zero; deckhand's model (SPEC §2) is k1 k2 p1 p2 k3 only: recalibrate "
               "without CALIB_RATIONAL_MODEL / THIN_PRISM / TILTED");
    }
  }
  c.distortion_raw = d.data;
  c.distortion = {d.data[0], d.data[1], d.data[2], d.data[3], n >= 5 ? d.data[4] : 0.0};
  return c;
}

OpenCvCalibration load_opencv_calibration(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError(path + ": cannot open calibration file");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_opencv_calibration(ss.str(), path);
}

}  // namespace deckhand
