// ViSP .cao V1 loader (the format read by vpMbTracker::loadCAOModel):
//
//   V1
//   load("part.cao", t=[x; y; z], tu=[a; b; c])   optional includes, right after V1
//   <n points>       then n lines "X Y Z"
//   <n lines>        then n lines "i j"                  (point indices)
//   <n faces>        then n lines "k l1 ... lk"          (faces from line indices)
//   <n faces>        then n lines "k p1 ... pk"          (faces from point indices)
//   <n cylinders>    then n lines "p1 p2 radius"
//   <n circles>      then n lines "radius pc p1 p2"
//
// A file may end between two sections: the absent ones are empty (newer ViSP
// files stop right after their load(...) lines; older ones after the faces).
// '#' starts a comment anywhere; "key=value" tokens (name=..., useLod=...,
// minLineLengthThreshold=..., ...) after a record are accepted and ignored.
// Every record is on one line. Point indices are local to their file. An
// included part's points are mapped by x = R(tu) x_part + t, composed with the
// including file's own transform; tu is theta*u, each component in radians
// unless suffixed "deg" ("rad" allowed), as in ViSP.
//
// Global vertex order: the main file's points first, then each load(...) in
// the order written, depth first (see model_loader.h). Edges: every line and
// every face side, deduplicated by unordered vertex pair, numbered in the
// order met (per file: lines, faces from lines, faces from points; files in
// the same order as the points). Cylinders and circles are not supported:
// they are checked and reported in SiteModel::warnings.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/base/error.h"
#include "core/scene/model_builder.h"
#include "core/scene/model_loader.h"
#include "core/scene/text_util.h"

namespace ulysse {
namespace {

namespace fs = std::filesystem;
using scene::ParseFiniteDouble;
using scene::ParseInteger;
using scene::TextLine;
using scene::Tokenize;

// Where .cao files come from: the file system or a map held in memory.
class CaoSource {
 public:
  virtual ~CaoSource() = default;
  virtual std::optional<std::string> Read(const std::string& path) const = 0;
  // The path named by load("include") inside the file `including`.
  virtual std::string Resolve(const std::string& including, const std::string& include) const = 0;
  // Identity of a file, to detect include cycles.
  virtual std::string Key(const std::string& path) const = 0;
};

class FileSource : public CaoSource {
 public:
  std::optional<std::string> Read(const std::string& path) const override {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  std::string Resolve(const std::string& including, const std::string& include) const override {
    const fs::path p(include);
    if (p.is_absolute()) return p.lexically_normal().string();
    return (fs::path(including).parent_path() / p).lexically_normal().string();
  }
  std::string Key(const std::string& path) const override {
    std::error_code ec;
    const fs::path c = fs::weakly_canonical(path, ec);
    return ec ? fs::absolute(path).lexically_normal().string() : c.string();
  }
};

class MapSource : public CaoSource {
 public:
  explicit MapSource(const std::map<std::string, std::string>& files) {
    for (const auto& [path, text] : files) files_[Normal(path)] = &text;
  }
  std::optional<std::string> Read(const std::string& path) const override {
    auto it = files_.find(Normal(path));
    if (it == files_.end()) return std::nullopt;
    return *it->second;
  }
  std::string Resolve(const std::string& including, const std::string& include) const override {
    const fs::path p(include);
    if (p.is_absolute()) return Normal(include);
    return Normal((fs::path(including).parent_path() / p).string());
  }
  std::string Key(const std::string& path) const override { return Normal(path); }

 private:
  static std::string Normal(const std::string& path) {
    return fs::path(path).lexically_normal().generic_string();
  }
  std::map<std::string, const std::string*> files_;
};

struct CaoInclude {
  std::string path;  // as written
  Rigid3 part_transform;
  int line = 0;
};

struct CaoLine {
  int a = 0, b = 0;
  int line = 0;
};

struct CaoFace {
  std::vector<int> points;  // local indices, in order
  int line = 0;
  std::string what;  // "face 2 of 6 (from points)"
};

struct CaoFile {
  std::vector<CaoInclude> includes;
  std::vector<Vector3> points;
  std::vector<CaoLine> lines;
  std::vector<CaoFace> faces;
  std::vector<std::string> warnings;
};

std::string Of(long long k, long long n) { return std::to_string(k) + " of " + std::to_string(n); }

bool IsParameter(const std::string& token) {
  const size_t eq = token.find('=');
  if (eq == std::string::npos || eq == 0) return false;
  for (size_t i = 0; i < eq; ++i) {
    const unsigned char c = token[i];
    if (!std::isalnum(c) && c != '_') return false;
  }
  return true;
}

// Parses one .cao file's text (no includes followed).
class CaoParser {
 public:
  CaoParser(std::string file, const std::string& text) : file_(std::move(file)) {
    lines_ = scene::SplitLines(text, '#', &last_line_);
  }

  CaoFile Parse() {
    CaoFile out;
    ParseHeader();
    while (!AtEnd() && StartsWithLoad(Peek().text)) out.includes.push_back(ParseLoad(Take()));

    // Newer ViSP files may stop anywhere between sections (after their
    // load(...) lines, say): a section that is absent is empty.
    const long long num_points = ReadCountOrEnd("points");
    if (num_points == 0 && out.includes.empty()) {
      throw ErrorAt(file_, current_line_, "no points defined (and no load(...) includes)");
    }
    for (long long k = 0; k < num_points; ++k) {
      const TextLine& l = TakeOrEof("point " + Of(k, num_points));
      const auto tok = Tokenize(l.text);
      const std::string what = "3 coordinates for point " + Of(k, num_points);
      if (tok.size() < 3) throw ErrorAt(file_, l.number, "expected " + what);
      Vector3 p;
      for (int c = 0; c < 3; ++c) {
        const auto v = ParseFiniteDouble(tok[c]);
        if (!v) throw ErrorAt(file_, l.number, "expected " + what + ", got '" + tok[c] + "'");
        p[c] = *v;
      }
      CheckTrailing(tok, 3, l.number, "point " + Of(k, num_points) + " (expected 3 coordinates)");
      out.points.push_back(p);
    }
    const int np = static_cast<int>(num_points);

    const long long num_lines = ReadCountOrEnd("lines");
    for (long long k = 0; k < num_lines; ++k) {
      const std::string what = "line " + Of(k, num_lines);
      const TextLine& l = TakeOrEof(what);
      const auto tok = Tokenize(l.text);
      if (tok.size() < 2) throw ErrorAt(file_, l.number, "expected 2 point indices for " + what);
      const int a = Index(tok[0], np, "point", l.number, what);
      const int b = Index(tok[1], np, "point", l.number, what);
      if (a == b) throw ErrorAt(file_, l.number, what + ": both ends are point " + std::to_string(a));
      CheckTrailing(tok, 2, l.number, what + " (expected 2 point indices)");
      out.lines.push_back({a, b, l.number});
    }

    const long long num_line_faces = ReadCountOrEnd("faces from lines");
    for (long long k = 0; k < num_line_faces; ++k) {
      const std::string what = "face " + Of(k, num_line_faces) + " (from lines)";
      const TextLine& l = TakeOrEof(what);
      const auto tok = Tokenize(l.text);
      const std::vector<int> ids =
          IndexList(tok, static_cast<int>(out.lines.size()), "line", l.number, what);
      out.faces.push_back({ChainLines(out.lines, ids, l.number, what), l.number, what});
    }

    const long long num_point_faces = ReadCountOrEnd("faces from points");
    for (long long k = 0; k < num_point_faces; ++k) {
      const std::string what = "face " + Of(k, num_point_faces) + " (from points)";
      const TextLine& l = TakeOrEof(what);
      const auto tok = Tokenize(l.text);
      out.faces.push_back({IndexList(tok, np, "point", l.number, what), l.number, what});
    }

    const long long num_cylinders = ReadCountOrEnd("cylinders");
    for (long long k = 0; k < num_cylinders; ++k) {
      const std::string what = "cylinder " + Of(k, num_cylinders);
      const TextLine& l = TakeOrEof(what);
      const auto tok = Tokenize(l.text);
      if (tok.size() < 3) {
        throw ErrorAt(file_, l.number, "expected 2 point indices and a radius for " + what);
      }
      const int a = Index(tok[0], np, "point", l.number, what);
      const int b = Index(tok[1], np, "point", l.number, what);
      const double r = Radius(tok[2], l.number, what);
      CheckTrailing(tok, 3, l.number, what + " (expected 2 point indices and a radius)");
      std::ostringstream w;
      w << file_ << ":" << l.number << ": " << what << " (axis points " << a << " and " << b
        << ", radius " << r << ") is not supported and was ignored";
      out.warnings.push_back(w.str());
    }

    const long long num_circles = ReadCountOrEnd("circles");
    for (long long k = 0; k < num_circles; ++k) {
      const std::string what = "circle " + Of(k, num_circles);
      const TextLine& l = TakeOrEof(what);
      const auto tok = Tokenize(l.text);
      if (tok.size() < 4) {
        throw ErrorAt(file_, l.number, "expected a radius and 3 point indices for " + what);
      }
      const double r = Radius(tok[0], l.number, what);
      const int c = Index(tok[1], np, "point", l.number, what);
      const int a = Index(tok[2], np, "point", l.number, what);
      const int b = Index(tok[3], np, "point", l.number, what);
      CheckTrailing(tok, 4, l.number, what + " (expected a radius and 3 point indices)");
      std::ostringstream w;
      w << file_ << ":" << l.number << ": " << what << " (radius " << r << ", centre point " << c
        << ", points " << a << " and " << b << ") is not supported and was ignored";
      out.warnings.push_back(w.str());
    }

    if (!AtEnd()) {
      const TextLine& l = Take();
      throw ErrorAt(file_, l.number, "unexpected content after the circles: '" + l.text + "'");
    }
    return out;
  }

 private:
  bool AtEnd() const { return next_ >= lines_.size(); }
  const TextLine& Peek() const { return lines_[next_]; }
  const TextLine& Take() {
    current_line_ = lines_[next_].number;
    return lines_[next_++];
  }
  const TextLine& TakeOrEof(const std::string& expected) {
    if (AtEnd()) throw ErrorAt(file_, last_line_, "unexpected end of file, expected " + expected);
    return Take();
  }

  void ParseHeader() {
    if (AtEnd()) throw ErrorAt(file_, last_line_, "empty file, expected header 'V1'");
    const TextLine& l = Take();
    const auto tok = Tokenize(l.text);
    if (tok[0] == "V1") {
      CheckTrailing(tok, 1, l.number, "header 'V1'");
      return;
    }
    if (tok[0].size() > 1 && tok[0][0] == 'V' && ParseInteger(tok[0].substr(1))) {
      throw ErrorAt(file_, l.number, "unsupported .cao version '" + tok[0] + "', expected 'V1'");
    }
    throw ErrorAt(file_, l.number, "expected header 'V1', got '" + l.text + "'");
  }

  static bool StartsWithLoad(const std::string& text) {
    if (text.size() < 4) return false;
    std::string head = text.substr(0, 4);
    std::transform(head.begin(), head.end(), head.begin(), [](unsigned char c) { return std::tolower(c); });
    return head == "load";
  }

  // A section count, or 0 when the file ends before it.
  long long ReadCountOrEnd(const std::string& what) { return AtEnd() ? 0 : ReadCount(what); }

  long long ReadCount(const std::string& what) {
    const TextLine& l = TakeOrEof("the number of " + what);
    const auto tok = Tokenize(l.text);
    const auto n = ParseInteger(tok[0]);
    if (!n || tok.size() != 1) {
      throw ErrorAt(file_, l.number, "expected the number of " + what + ", got '" + l.text + "'");
    }
    if (*n < 0 || *n > 100000000) {
      throw ErrorAt(file_, l.number, "the number of " + what + " must be in [0, 1e8], got " + tok[0]);
    }
    return *n;
  }

  void CheckTrailing(const std::vector<std::string>& tok, size_t from, int line,
                     const std::string& context) const {
    for (size_t i = from; i < tok.size(); ++i) {
      if (!IsParameter(tok[i])) {
        throw ErrorAt(file_, line, "unexpected '" + tok[i] + "' after " + context);
      }
    }
  }

  int Index(const std::string& token, int count, const std::string& kind, int line,
            const std::string& what) const {
    const auto v = ParseInteger(token);
    if (!v) throw ErrorAt(file_, line, "expected a " + kind + " index for " + what + ", got '" + token + "'");
    if (*v < 0 || *v >= count) {
      throw ErrorAt(file_, line, what + ": " + kind + " index " + token + " out of range [0, " +
                                     std::to_string(count) + ")");
    }
    return static_cast<int>(*v);
  }

  double Radius(const std::string& token, int line, const std::string& what) const {
    const auto r = ParseFiniteDouble(token);
    if (!r || *r <= 0) {
      throw ErrorAt(file_, line, "expected a positive radius for " + what + ", got '" + token + "'");
    }
    return *r;
  }

  // "k i1 ... ik [key=value...]": k indices into [0, count).
  std::vector<int> IndexList(const std::vector<std::string>& tok, int count, const std::string& kind,
                             int line, const std::string& what) const {
    const auto n = ParseInteger(tok[0]);
    if (!n || *n < 0) {
      throw ErrorAt(file_, line, "expected the number of " + kind + "s of " + what + ", got '" + tok[0] + "'");
    }
    const std::string expected = "expected " + tok[0] + " " + kind + " indices for " + what;
    if (static_cast<long long>(tok.size()) - 1 < *n) {
      throw ErrorAt(file_, line, expected + ", got " + std::to_string(tok.size() - 1));
    }
    std::vector<int> ids;
    for (long long i = 1; i <= *n; ++i) ids.push_back(Index(tok[i], count, kind, line, what));
    CheckTrailing(tok, static_cast<size_t>(*n + 1), line, what + " (" + expected + ")");
    return ids;
  }

  // The polygon bounded by lines `ids`, walked from the first line's first point
  // along its direction (so the winding follows the first line).
  std::vector<int> ChainLines(const std::vector<CaoLine>& lines, const std::vector<int>& ids, int line,
                              const std::string& what) const {
    if (ids.size() < 3) {
      throw ErrorAt(file_, line, what + ": a face needs at least 3 lines, got " + std::to_string(ids.size()));
    }
    std::vector<bool> used(ids.size(), false);
    std::vector<int> polygon{lines[ids[0]].a};
    int current = lines[ids[0]].b;
    used[0] = true;
    for (size_t step = 1; step < ids.size(); ++step) {
      polygon.push_back(current);
      bool found = false;
      for (size_t i = 0; i < ids.size() && !found; ++i) {
        if (used[i]) continue;
        const CaoLine& l = lines[ids[i]];
        if (l.a == current || l.b == current) {
          current = l.a == current ? l.b : l.a;
          used[i] = found = true;
        }
      }
      if (!found) {
        throw ErrorAt(file_, line, what + ": its lines do not form a closed polygon (no line continues from point " +
                                       std::to_string(current) + ")");
      }
    }
    if (current != polygon.front()) {
      throw ErrorAt(file_, line, what + ": its lines do not form a closed polygon");
    }
    return polygon;
  }

  // load("path", t=[x; y; z], tu=[a; b; c]); t and tu optional, in any order.
  CaoInclude ParseLoad(const TextLine& l) {
    const std::string& s = l.text;
    size_t i = 4;
    auto fail = [&](const std::string& m) -> Error {
      return ErrorAt(file_, l.number, "expected load(\"file.cao\", t=[x; y; z], tu=[a; b; c]): " + m);
    };
    auto skip = [&] {
      while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    };
    skip();
    if (i >= s.size() || s[i] != '(') throw fail("missing '('");
    ++i;
    skip();
    if (i >= s.size() || s[i] != '"') throw fail("the file name must be in double quotes");
    const size_t close = s.find('"', i + 1);
    if (close == std::string::npos) throw fail("unterminated file name");
    CaoInclude inc;
    inc.line = l.number;
    inc.path = s.substr(i + 1, close - i - 1);
    if (inc.path.empty()) throw fail("empty file name");
    i = close + 1;
    Vector3 t = Vector3::Zero(), tu = Vector3::Zero();
    bool have_t = false, have_tu = false;
    while (true) {
      skip();
      if (i >= s.size()) throw fail("missing ')'");
      if (s[i] == ')') {
        ++i;
        break;
      }
      if (s[i] != ',') throw fail(std::string("unexpected '") + s[i] + "'");
      ++i;
      skip();
      const size_t eq = s.find('=', i);
      if (eq == std::string::npos) throw fail("expected t=[...] or tu=[...]");
      const std::string key(scene::Trim(std::string_view(s).substr(i, eq - i)));
      if (key != "t" && key != "tu") throw fail("unknown parameter '" + key + "' (expected t or tu)");
      if ((key == "t" && have_t) || (key == "tu" && have_tu)) throw fail(key + " given twice");
      i = eq + 1;
      skip();
      if (i >= s.size() || s[i] != '[') throw fail(key + " must be [a; b; c]");
      const size_t end = s.find(']', i);
      if (end == std::string::npos) throw fail("missing ']' after " + key + "=[");
      const std::string body = s.substr(i + 1, end - i - 1);
      i = end + 1;
      std::vector<std::string> parts;
      std::stringstream ss(body);
      for (std::string part; std::getline(ss, part, ';');) parts.push_back(part);
      if (parts.size() != 3) throw fail(key + " needs 3 values separated by ';', got '" + body + "'");
      for (int c = 0; c < 3; ++c) {
        std::string v(scene::Trim(parts[c]));
        double scale = 1.0;
        if (key == "tu") {
          auto strip = [&](const std::string& unit) {
            if (v.size() >= unit.size() && v.compare(v.size() - unit.size(), unit.size(), unit) == 0) {
              v = std::string(scene::Trim(v.substr(0, v.size() - unit.size())));
              return true;
            }
            return false;
          };
          if (strip("deg")) scale = Deg2Rad(1.0);
          else strip("rad");
        }
        const auto value = ParseFiniteDouble(v);
        if (!value) throw fail("bad value '" + std::string(scene::Trim(parts[c])) + "' in " + key);
        (key == "t" ? t : tu)[c] = *value * scale;
      }
      (key == "t" ? have_t : have_tu) = true;
    }
    skip();
    if (i < s.size()) throw fail("unexpected '" + s.substr(i) + "' after ')'");
    const double angle = tu.norm();
    const Matrix3 R = angle > 0 ? AxisAngle(tu / angle, angle) : Matrix3::Identity();
    inc.part_transform = Rigid3(R, t);
    return inc;
  }

  std::string file_;
  std::vector<TextLine> lines_;
  size_t next_ = 0;
  int last_line_ = 1;
  int current_line_ = 1;
};

constexpr int kMaxIncludeDepth = 64;

// Follows includes and puts the parts together into one SiteModel.
class CaoAssembler {
 public:
  explicit CaoAssembler(const CaoSource& source) : source_(source), builder_(&model_) {}

  SiteModel Load(const std::string& main_file) {
    const auto text = source_.Read(main_file);
    if (!text) throw Error(main_file + ": cannot open file");
    model_.name = std::filesystem::path(main_file).filename().string();
    stack_.push_back({source_.Key(main_file), main_file});
    LoadFile(main_file, *text, Rigid3());
    return std::move(model_);
  }

 private:
  void LoadFile(const std::string& path, const std::string& text, const Rigid3& world_from_part) {
    CaoFile file = CaoParser(path, text).Parse();
    const int base = static_cast<int>(model_.vertices.size());
    for (const Vector3& p : file.points) model_.vertices.push_back(world_from_part * p);
    for (const CaoLine& l : file.lines) builder_.AddEdge(base + l.a, base + l.b);
    for (CaoFace& f : file.faces) {
      for (int& v : f.points) v += base;
      builder_.AddFaceSides(builder_.AddFace(std::move(f.points), path, f.line, f.what));
    }
    for (std::string& w : file.warnings) model_.warnings.push_back(std::move(w));

    for (const CaoInclude& inc : file.includes) {
      const std::string child = source_.Resolve(path, inc.path);
      const std::string key = source_.Key(child);
      for (const auto& [k, name] : stack_) {
        if (k != key) continue;
        std::string chain;
        for (const auto& entry : stack_) chain += entry.second + " -> ";
        throw ErrorAt(path, inc.line, "include cycle: " + chain + child);
      }
      if (static_cast<int>(stack_.size()) >= kMaxIncludeDepth) {
        throw ErrorAt(path, inc.line, "includes nested deeper than " + std::to_string(kMaxIncludeDepth));
      }
      const auto child_text = source_.Read(child);
      if (!child_text) {
        throw ErrorAt(path, inc.line, "cannot open included file '" + inc.path + "' (resolved to '" + child + "')");
      }
      stack_.push_back({key, child});
      try {
        LoadFile(child, *child_text, world_from_part * inc.part_transform);
      } catch (const Error& e) {
        throw Error(std::string(e.what()) + " (included from " + path + ":" + std::to_string(inc.line) + ")");
      }
      stack_.pop_back();
    }
  }

  const CaoSource& source_;
  SiteModel model_;
  scene::ModelBuilder builder_;
  std::vector<std::pair<std::string, std::string>> stack_;  // (key, display path)
};

}  // namespace

SiteModel LoadCao(const std::filesystem::path& path) {
  FileSource source;
  return CaoAssembler(source).Load(path.string());
}

SiteModel LoadCaoFromFiles(const std::map<std::string, std::string>& files, const std::string& main_file) {
  MapSource source(files);
  return CaoAssembler(source).Load(main_file);
}

}  // namespace ulysse
