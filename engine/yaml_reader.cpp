#include "engine/yaml_reader.h"

#include <cmath>
#include <fstream>
#include <set>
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

YAML::Node YamlReader::LoadDocument(const std::string& file) {
  const std::string text = ReadInputFile(file);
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
