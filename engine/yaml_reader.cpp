#include "engine/yaml_reader.h"

#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <vector>
#include <cstdio>
#include <sstream>

namespace skystop {
std::string DescribeNode(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "'" + n.Scalar() + "'";
}

namespace {

std::string Describe(const YAML::Node& n) { return DescribeNode(n); }

bool ParseDouble(const YAML::Node& n, double* out) {
  if (!n.IsScalar()) return false;
  const std::string& s = n.Scalar();
  if (s.empty()) return false;
  // YAML's special floats: accepted by the parser, rejected by range checks below.
  if (s == ".nan" || s == ".NaN" || s == ".NAN") {
    *out = std::nan("");
    return true;
  }
  try {
    size_t used = 0;
    *out = std::stod(s, &used);
    return used == s.size();
  } catch (...) {
    return false;
  }
}

}  // namespace

YamlReader::YamlReader(const YAML::Node& node, std::string file, std::string path)
    : node_(node), file_(std::move(file)), path_(std::move(path)) {}

namespace {

// Refuses what yaml-cpp accepts silently: a key given twice (the first would win), a list or
// map used as a key, and a second document after the first.
void CheckStrict(const YAML::Node& n, const std::string& file) {
  if (n.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      const int line = kv.first.Mark().line + 1;
      if (!kv.first.IsScalar())
        throw InputError(InputMessage(file, line, "", "expected a plain key, got a list or a map used as a key"));
      if (!seen.insert(kv.first.Scalar()).second)
        throw InputError(InputMessage(file, line, kv.first.Scalar(), "given twice (each key once)"));
      CheckStrict(kv.second, file);
    }
  } else if (n.IsSequence()) {
    for (const auto& e : n) CheckStrict(e, file);
  }
}

}  // namespace

namespace {

// Checks the text before yaml-cpp sees it. yaml-cpp 0.7 hangs for minutes and allocates
// gigabytes on some malformed flow collections (the world fuzzer found a 506-byte file whose
// stray '}' closes nothing: `skystop run` was killed by the OOM killer after 2 minutes), and
// recurses without bound on deep nesting. So: only printable characters (the YAML spec's
// c-printable; tabs and line breaks allowed), and flow brackets that match, nested at most
// kMaxFlowDepth deep. Brackets count where YAML reads them as flow indicators: anywhere
// inside a flow collection, and at the start of a value outside one.
// The key a line starts with ("  name: x" -> "name"), for messages; "" when none.
std::string LineKey(const std::string& text, size_t line_start) {
  const size_t end = text.find('\n', line_start);
  const std::string l = text.substr(line_start, end == std::string::npos ? std::string::npos : end - line_start);
  const size_t a = l.find_first_not_of(" -");
  const size_t colon = l.find(':');
  if (a == std::string::npos || colon == std::string::npos || colon <= a) return "";
  const std::string k = l.substr(a, colon - a);
  for (char c : k)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return "";
  return k;
}

void CheckYamlText(const std::string& text, const std::string& file) {
  constexpr size_t kMaxFlowDepth = 32;
  size_t line_start = 0;
  std::vector<std::pair<char, int>> open;  // bracket, line
  char quote = 0;
  int line = 1;
  bool value_start = true;  // block context: at the start of a value (after "key: ", "- ")
  char prev = '\n';
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char u = static_cast<unsigned char>(text[i]);
    const char c = text[i];
    if ((u < 0x20 && c != '\t' && c != '\n' && c != '\r') || u == 0x7f)
      throw InputError(InputMessage(file, line, LineKey(text, line_start), "expected text (YAML allows no control character 0x" +
                                                        [&] { char b[8]; std::snprintf(b, sizeof b, "%02X", u); return std::string(b); }() + ")"));
    if (u >= 0x80) {  // UTF-8 (YAML's encoding): a lead byte and its continuation bytes
      const int n = (u >> 5) == 0x6 ? 2 : (u >> 4) == 0xe ? 3 : (u >> 3) == 0x1e ? 4 : 0;
      bool ok = n > 0 && i + n <= text.size();
      for (int k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(text[i + k]) & 0xc0) == 0x80;
      if (!ok) throw InputError(InputMessage(file, line, LineKey(text, line_start), "expected UTF-8 text (YAML's encoding)"));
      i += n - 1;
      prev = 'a';
      if (open.empty()) value_start = false;
      continue;
    }
    if (c == '\n') {
      ++line;
      line_start = i + 1;
      if (open.empty() && !quote) value_start = true;
      prev = c;
      continue;
    }
    if (quote) {
      if (quote == '"' && c == '\\') { ++i; prev = 0; continue; }
      if (c == quote) {
        if (quote == '\'' && i + 1 < text.size() && text[i + 1] == '\'') { ++i; continue; }
        quote = 0;
      }
      prev = c;
      continue;
    }
    if (c == '#' && (prev == ' ' || prev == '\t' || prev == '\n')) {  // a comment to the line's end
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
      continue;
    }
    const bool in_flow = !open.empty();
    if ((c == '"' || c == '\'') && (in_flow ? (prev == '[' || prev == '{' || prev == ',' || prev == ' ' || prev == ':') : value_start)) {
      quote = c;
    } else if ((c == '[' || c == '{') && (in_flow || value_start)) {
      open.emplace_back(c, line);
      if (open.size() > kMaxFlowDepth)
        throw InputError(InputMessage(file, line, "", "expected flow collections nested at most " +
                                                          std::to_string(kMaxFlowDepth) + " deep"));
    } else if ((c == ']' || c == '}') && in_flow) {
      const char want = open.back().first == '[' ? ']' : '}';
      if (c != want)
        throw InputError(InputMessage(file, line, "", std::string("YAML syntax error: '") + c + "' closes the '" +
                                                          open.back().first + "' opened at line " +
                                                          std::to_string(open.back().second)));
      open.pop_back();
    } else if ((c == ']' || c == '}') && value_start) {
      throw InputError(InputMessage(file, line, "", std::string("YAML syntax error: '") + c + "' closes nothing"));
    } else if (c == ',' && !in_flow && value_start) {
      // No plain scalar starts with ','; yaml-cpp 0.7 loops for ever on one (a file holding
      // just "," hung `skystop run`: the fuzzer's find).
      throw InputError(InputMessage(file, line, "", "YAML syntax error: ',' outside a flow collection"));
    } else if (!in_flow && c != ' ' && c != '\t') {
      // "key: " and "- " (and "? ") start a value; anything else is inside a plain scalar.
      const bool indicator = (c == ':' || c == '-' || c == '?') &&
                             (i + 1 >= text.size() || text[i + 1] == ' ' || text[i + 1] == '\n');
      value_start = indicator;
    }
    prev = c;
  }
  if (!open.empty())
    throw InputError(InputMessage(file, open.back().second, "", std::string("YAML syntax error: the '") +
                                                                   open.back().first + "' opened here is never closed"));
}

}  // namespace

YAML::Node YamlReader::LoadDocument(const std::string& file) {
  const std::string text = ReadInputFile(file);
  CheckYamlText(text, file);
  try {
    std::vector<YAML::Node> docs = YAML::LoadAll(text);
    if (docs.size() > 1)
      throw InputError(InputMessage(file, docs[1].Mark().line + 1, "",
                                    "expected one YAML document, got a second one"));
    YAML::Node n = docs.empty() ? YAML::Node() : docs[0];
    CheckStrict(n, file);
    return n;
  } catch (const YAML::Exception& e) {
    throw InputError(InputMessage(file, e.mark.line + 1, "", "YAML syntax error: " + e.msg));
  }
}

YAML::Node YamlReader::LoadFile(const std::string& file) {
  YAML::Node n = LoadDocument(file);
  if (!n.IsMap()) throw InputError(InputMessage(file, 1, "", "expected a YAML mapping at the top level"));
  return n;
}

int YamlReader::Line() const {
  return node_.IsDefined() ? node_.Mark().line + 1 : 0;
}

std::string YamlReader::Field(const char* key) const {
  if (path_.empty()) return key;
  if (key[0] == '[') return path_ + key;
  return path_ + "." + key;
}

void YamlReader::Fail(const char* key, const std::string& what) const {
  const YAML::Node n = node_.IsMap() ? node_[key] : YAML::Node();
  const int line = (n.IsDefined() && n.Mark().line >= 0) ? n.Mark().line + 1 : Line();
  throw InputError(InputMessage(file_, line, Field(key), what));
}

void YamlReader::FailHere(const std::string& what) const {
  throw InputError(InputMessage(file_, Line(), path_, what));
}

void YamlReader::RequireKeys(std::initializer_list<const char*> known) const {
  if (!node_.IsMap()) FailHere("expected a mapping, got " + Describe(node_));
  std::set<std::string> ok(known.begin(), known.end());
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (!ok.count(k)) {
      std::string list;
      for (const char* s : known) list += std::string(list.empty() ? "" : ", ") + s;
      throw InputError(InputMessage(file_, kv.first.Mark().line + 1, Field(k.c_str()),
                                    "unknown key (expected one of: " + list + ")"));
    }
  }
}

bool YamlReader::Has(const char* key) const {
  return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
}

YamlReader YamlReader::Child(const char* key) const {
  if (!Has(key)) Fail(key, "required, missing");
  return YamlReader(node_[key], file_, Field(key));
}

size_t YamlReader::Size() const {
  if (!node_.IsSequence()) FailHere("expected a list, got " + Describe(node_));
  return node_.size();
}

YamlReader YamlReader::At(size_t i) const {
  return YamlReader(node_[i], file_, path_ + "[" + std::to_string(i) + "]");
}

double YamlReader::AsNumber() const {
  double v = 0;
  if (!ParseDouble(node_, &v) || !std::isfinite(v))
    FailHere("expected a finite number, got " + Describe(node_));
  return v;
}

Eigen::VectorXd YamlReader::AsVector(int n) const {
  if (!node_.IsSequence() || static_cast<int>(node_.size()) != n)
    FailHere("expected a list of " + std::to_string(n) + " numbers, got " + Describe(node_));
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = At(i).AsNumber();
  return v;
}

double YamlReader::Number(const char* key) const {
  if (!Has(key)) Fail(key, "required number, missing");
  return YamlReader(node_[key], file_, Field(key)).AsNumber();
}

double YamlReader::Number(const char* key, double fallback) const {
  return Has(key) ? Number(key) : fallback;
}

double YamlReader::PositiveNumber(const char* key) const {
  const double v = Number(key);
  if (!(v > 0)) Fail(key, "expected a positive number, got " + Describe(node_[key]));
  return v;
}

double YamlReader::NonNegative(const char* key, double fallback) const {
  if (!Has(key)) return fallback;
  const double v = Number(key);
  if (v < 0) Fail(key, "expected a number >= 0, got " + Describe(node_[key]));
  return v;
}

long long YamlReader::Integer(const char* key, long long fallback) const {
  if (!Has(key)) return fallback;
  const YAML::Node n = node_[key];
  double v = 0;
  if (!ParseDouble(n, &v) || !std::isfinite(v) || v != std::floor(v) || std::fabs(v) > 9e15)
    Fail(key, "expected an integer, got " + Describe(n));
  return static_cast<long long>(v);
}

bool YamlReader::Bool(const char* key, bool fallback) const {
  if (!Has(key)) return fallback;
  const YAML::Node n = node_[key];
  const std::string s = n.IsScalar() ? n.Scalar() : "";
  if (s == "true" || s == "True" || s == "yes") return true;
  if (s == "false" || s == "False" || s == "no") return false;
  Fail(key, "expected true or false, got " + Describe(n));
}

std::string YamlReader::String(const char* key) const {
  if (!Has(key)) Fail(key, "required string, missing");
  const YAML::Node n = node_[key];
  if (!n.IsScalar() || n.Scalar().empty()) Fail(key, "expected a string, got " + Describe(n));
  return n.Scalar();
}

std::string YamlReader::String(const char* key, const std::string& fallback) const {
  return Has(key) ? String(key) : fallback;
}

Eigen::VectorXd YamlReader::Vector(const char* key, int n) const {
  if (!Has(key)) Fail(key, "required list of " + std::to_string(n) + " numbers, missing");
  return YamlReader(node_[key], file_, Field(key)).AsVector(n);
}

}  // namespace skystop
