#include "engine/yaml_reader.h"

#include "engine/number.h"

#include <yaml.h>

#include <cctype>
#include <cmath>
#include <fstream>
#include <new>
#include <set>
#include <vector>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace skystop {
std::string DescribeNode(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "'" + n.Scalar() + "'";
}

namespace {

// The most nodes a document may hold, counted twice: as libyaml's events before any tree is
// built (so a 60 MB document is refused after reading a million of them, in bounded memory),
// then in the tree with each use of an alias (*name) counted: "&a [*a]" made a cycle that
// every walk of the tree followed until the stack overflowed, and ten lists of ten aliases of
// the one before expand to 10^10 nodes.
constexpr size_t kMaxNodes = 1000000;

std::string Describe(const YAML::Node& n) { return DescribeNode(n); }

// The one number grammar (engine/number.h): YAML's decimal floats, no hex, no spaces, no
// special values where a finite number is expected.
bool ParseDouble(const YAML::Node& n, double* out) {
  return n.IsScalar() && ParseDecimal(n.Scalar(), out);
}

}  // namespace

YamlReader::YamlReader(const YAML::Node& node, std::string file, std::string path)
    : node_(node), file_(std::move(file)), path_(std::move(path)) {}

namespace {

// Refuses what yaml-cpp accepts silently: a key given twice (the first would win), a list or
// map used as a key, and a second document after the first; and more than kMaxNodes nodes
// with aliases expanded.
void CheckStrict(const YAML::Node& n, const std::string& file, std::vector<YAML::Node>& path, size_t& count) {
  if (++count > kMaxNodes)
    throw InputError(InputMessage(file, n.Mark().line + 1, "",
                                  "expected at most " + std::to_string(kMaxNodes) +
                                      " YAML nodes, each use of an alias (*name) counted"));
  if (!n.IsMap() && !n.IsSequence()) return;
  for (const YAML::Node& a : path)
    if (n.is(a))
      throw InputError(InputMessage(file, n.Mark().line + 1, "",
                                    "expected no alias (*name) inside the node it names (a cycle)"));
  path.push_back(n);
  if (n.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      const int line = kv.first.Mark().line + 1;
      if (!kv.first.IsScalar())
        throw InputError(InputMessage(file, line, "", "expected a plain key, got a list or a map used as a key"));
      if (!seen.insert(kv.first.Scalar()).second)
        throw InputError(InputMessage(file, line, kv.first.Scalar(), "given twice (each key once)"));
      CheckStrict(kv.second, file, path, count);
    }
  } else {
    for (const auto& e : n) CheckStrict(e, file, path, count);
  }
  path.pop_back();
}

void CheckStrict(const YAML::Node& n, const std::string& file) {
  std::vector<YAML::Node> path;
  size_t count = 0;
  CheckStrict(n, file, path, count);
}

}  // namespace

namespace {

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

// Only YAML's printable characters (the spec's c-printable: tabs and line breaks allowed) in
// valid UTF-8, with the line and key of the first that is not, in words a user can act on.
void CheckCharacters(const std::string& text, const std::string& file) {
  size_t line_start = 0;
  int line = 1;
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char u = static_cast<unsigned char>(text[i]);
    if (u == '\n') {
      ++line;
      line_start = i + 1;
    } else if ((u < 0x20 && u != '\t' && u != '\r') || u == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "%02X", u);
      throw InputError(InputMessage(file, line, LineKey(text, line_start),
                                    std::string("expected text (YAML allows no control character 0x") + hex + ")"));
    }
  }
  const size_t bad = FirstInvalidUtf8(text);
  if (bad != std::string::npos) {
    const size_t start = text.rfind('\n', bad);
    throw InputError(InputMessage(file, LineOf(text, bad), LineKey(text, start == std::string::npos ? 0 : start + 1),
                                  "expected UTF-8 text (YAML's encoding)"));
  }
}

constexpr int kMaxDepth = 32;  // collections inside collections, flow or block

// Checks the text before yaml-cpp sees it. yaml-cpp 0.7 loops for ever, allocating until
// the OOM killer comes, on many malformed documents (the fuzzers found ",", "!tag ,", a stray
// '}', invalid UTF-8 in a comment, a bad block scalar header, ...), and recurses without
// bound on deep nesting. libyaml, YAML's reference C parser, reads the same text as events
// first: any syntax error is reported from there (its line and its words), and what reaches
// yaml-cpp is one well-formed document nested at most kMaxDepth deep.
void CheckYamlText(const std::string& text, const std::string& file) {
  CheckCharacters(text, file);
  yaml_parser_t parser;
  if (!yaml_parser_initialize(&parser)) throw std::bad_alloc();
  struct Guard {
    yaml_parser_t* p;
    ~Guard() { yaml_parser_delete(p); }
  } guard{&parser};
  yaml_parser_set_input_string(&parser, reinterpret_cast<const unsigned char*>(text.data()), text.size());
  int depth = 0, documents = 0;
  size_t nodes = 0;
  for (bool end = false; !end;) {
    yaml_event_t event;
    if (!yaml_parser_parse(&parser, &event)) {
      std::string what = std::string("YAML syntax error: ") + (parser.problem ? parser.problem : "unreadable");
      if (parser.context) what += std::string(" (") + parser.context + ")";
      throw InputError(InputMessage(file, static_cast<int>(parser.problem_mark.line) + 1, "", what));
    }
    const int line = static_cast<int>(event.start_mark.line) + 1;
    const yaml_event_type_t type = event.type;
    yaml_event_delete(&event);
    if ((type == YAML_SCALAR_EVENT || type == YAML_ALIAS_EVENT || type == YAML_SEQUENCE_START_EVENT ||
         type == YAML_MAPPING_START_EVENT) && ++nodes > kMaxNodes)
      throw InputError(InputMessage(file, line, "", "expected at most " + std::to_string(kMaxNodes) +
                                                        " YAML nodes (values, lists and mappings)"));
    switch (type) {
      case YAML_DOCUMENT_START_EVENT:
        if (++documents > 1)
          throw InputError(InputMessage(file, line, "", "expected one YAML document, got a second one"));
        break;
      case YAML_SEQUENCE_START_EVENT:
      case YAML_MAPPING_START_EVENT:
        if (++depth > kMaxDepth)
          throw InputError(InputMessage(file, line, "", "expected lists and mappings nested at most " +
                                                            std::to_string(kMaxDepth) + " deep"));
        break;
      case YAML_SEQUENCE_END_EVENT:
      case YAML_MAPPING_END_EVENT:
        --depth;
        break;
      case YAML_STREAM_END_EVENT:
        end = true;
        break;
      default:
        break;
    }
  }
}

}  // namespace

YAML::Node YamlReader::LoadText(const std::string& text, const std::string& file) {
  CheckYamlText(text, file);
  try {
    YAML::Node n = YAML::Load(text);
    CheckStrict(n, file);
    return n;
  } catch (const YAML::Exception& e) {
    throw InputError(InputMessage(file, e.mark.line + 1, "", "YAML syntax error: " + e.msg));
  }
}

YAML::Node YamlReader::LoadDocument(const std::string& file) { return LoadText(ReadInputFile(file), file); }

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
  // Digits, or a decimal with an integral value ("7.0", "1e3"), within +-9e15.
  long long i = 0;
  if (n.IsScalar() && ParseInt64(n.Scalar(), &i, -9000000000000000ll, 9000000000000000ll)) return i;
  double v = 0;
  if (!ParseDouble(n, &v) || v != std::floor(v) || std::fabs(v) > 9e15)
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
