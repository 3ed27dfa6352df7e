#pragma once
/// A parsed YAML document (libyaml) as a small tree that remembers where every node came from,
/// so later checks can name file, line and key. Anchors and aliases are refused: a config file
/// should read as what it is.

#include <string>
#include <utility>
#include <vector>

namespace valved {

struct YamlNode {
  enum class Kind { kScalar, kSequence, kMapping };

  Kind kind = Kind::kScalar;
  std::string scalar;                                 ///< kScalar: the text as written
  bool quoted = false;                                ///< kScalar: written in quotes
  std::vector<YamlNode> items;                        ///< kSequence
  std::vector<std::pair<std::string, YamlNode>> map;  ///< kMapping, in file order
  int line = 0;                                       ///< 1-based
  int column = 0;                                     ///< 1-based
  int key_line = 0;                                   ///< line of the key naming it (0 at the root)

  // Declared here, defaulted in yaml_node.cpp where YamlNode is complete: clang 14 with libstdc++
  // 12 refuses the implicit ones (std::pair<std::string, YamlNode> is instantiated while YamlNode
  // is still incomplete).
  YamlNode();
  YamlNode(const YamlNode&);
  YamlNode(YamlNode&&) noexcept;
  YamlNode& operator=(const YamlNode&);
  YamlNode& operator=(YamlNode&&) noexcept;
  ~YamlNode();

  const char* kind_name() const noexcept;
};

/// Parses a file; throws ConfigError naming the file (and line) when it cannot be read, is not
/// valid YAML, has duplicate keys, non-scalar keys, aliases or more than one document.
YamlNode parse_yaml_file(const std::string& path);

/// Parses text; `name` stands for the file in error messages.
YamlNode parse_yaml_string(const std::string& text, const std::string& name);

}  // namespace valved
