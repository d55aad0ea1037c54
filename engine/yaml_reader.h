#pragma once
// Strict YAML field access for config files: every key must be known, every value of the
// expected type and range; each failure throws InputError naming file, line and field.

#include "engine/errors.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>

#include <initializer_list>
#include <string>

namespace skystop {

/// What a node holds, for messages: "'text'", "a list", "a mapping" or "nothing".
std::string DescribeNode(const YAML::Node& n);

/// Wraps a YAML mapping node with the file name and a dotted field path for messages.
class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string file, std::string path = "");

  /// Parses a file whose top level is a mapping; a missing, irregular or oversized file, a
  /// syntax error, a duplicate key, a non-scalar key or a second document throws InputError.
  static YAML::Node LoadFile(const std::string& file);
  /// The same checks, any top level (an empty file is a null node).
  static YAML::Node LoadDocument(const std::string& file);
  /// The same checks on text (a file's, or a command-line value's); `file` names it in
  /// messages. The one way YAML is parsed: yaml-cpp never sees unchecked text.
  static YAML::Node LoadText(const std::string& text, const std::string& file);

  /// Throws if the node is not a mapping, or has a key outside `known`.
  void RequireKeys(std::initializer_list<const char*> known) const;
  bool Has(const char* key) const;
  /// Throws naming `key` when absent.
  YamlReader Child(const char* key) const;
  YamlReader At(size_t i) const;  ///< element i of a sequence
  size_t Size() const;            ///< sequence length (throws if not a sequence)
  bool IsSequence() const { return node_.IsSequence(); }
  bool IsScalar() const { return node_.IsScalar(); }

  double Number(const char* key) const;                    ///< required finite number
  double Number(const char* key, double fallback) const;   ///< optional
  double PositiveNumber(const char* key) const;            ///< required, > 0
  double NonNegative(const char* key, double fallback) const;
  long long Integer(const char* key, long long fallback) const;
  bool Bool(const char* key, bool fallback) const;
  std::string String(const char* key) const;
  std::string String(const char* key, const std::string& fallback) const;
  Eigen::VectorXd Vector(const char* key, int n) const;  ///< a sequence of n numbers
  /// This node as a number / vector (for sequence elements).
  double AsNumber() const;
  Eigen::VectorXd AsVector(int n) const;

  int Line() const;  ///< 1-based, 0 when unknown
  std::string Field(const char* key) const;
  [[noreturn]] void Fail(const char* key, const std::string& what) const;
  [[noreturn]] void FailHere(const std::string& what) const;
  const std::string& file() const { return file_; }

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
};

}  // namespace skystop
