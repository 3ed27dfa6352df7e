#include "daemon/config/yaml_node.hpp"

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include <yaml.h>

#include "daemon/config/config_error.hpp"

namespace valved {

YamlNode::YamlNode() = default;
YamlNode::YamlNode(const YamlNode&) = default;
YamlNode::YamlNode(YamlNode&&) noexcept = default;
YamlNode& YamlNode::operator=(const YamlNode&) = default;
YamlNode& YamlNode::operator=(YamlNode&&) noexcept = default;
YamlNode::~YamlNode() = default;

const char* YamlNode::kind_name() const noexcept {
  switch (kind) {
    case Kind::kScalar:
      return "a scalar";
    case Kind::kSequence:
      return "a sequence";
    case Kind::kMapping:
      return "a mapping";
  }
  return "?";
}

namespace {

struct Parser {
  yaml_parser_t parser{};
  const std::string& name;

  explicit Parser(const std::string& n) : name(n) { yaml_parser_initialize(&parser); }
  ~Parser() { yaml_parser_delete(&parser); }
  Parser(const Parser&) = delete;
  Parser& operator=(const Parser&) = delete;

  // libyaml fills events; one RAII holder per event.
  struct Event {
    yaml_event_t e{};
    ~Event() { yaml_event_delete(&e); }
  };

  void next(Event& ev) {
    if (yaml_parser_parse(&parser, &ev.e) == 0) {
      const int line = static_cast<int>(parser.problem_mark.line) + 1;
      std::string what = "YAML syntax error: ";
      what += parser.problem != nullptr ? parser.problem : "unknown problem";
      if (parser.context != nullptr) {
        what += std::string(" (") + parser.context + ")";
      }
      throw ConfigError(name, line, "", what);
    }
  }

  static int line_of(const yaml_event_t& e) { return static_cast<int>(e.start_mark.line) + 1; }
  static int col_of(const yaml_event_t& e) { return static_cast<int>(e.start_mark.column) + 1; }

  // Parses the node whose first event is `first` (already read).
  YamlNode node(const yaml_event_t& first, int depth) {
    if (depth > 64) throw ConfigError(name, line_of(first), "", "nesting deeper than 64 levels");
    YamlNode n;
    n.line = line_of(first);
    n.column = col_of(first);
    switch (first.type) {
      case YAML_SCALAR_EVENT:
        n.kind = YamlNode::Kind::kScalar;
        n.scalar.assign(reinterpret_cast<const char*>(first.data.scalar.value), first.data.scalar.length);
        n.quoted = first.data.scalar.style == YAML_SINGLE_QUOTED_SCALAR_STYLE ||
                   first.data.scalar.style == YAML_DOUBLE_QUOTED_SCALAR_STYLE;
        return n;
      case YAML_SEQUENCE_START_EVENT:
        n.kind = YamlNode::Kind::kSequence;
        for (;;) {
          Event ev;
          next(ev);
          if (ev.e.type == YAML_SEQUENCE_END_EVENT) return n;
          n.items.push_back(node(ev.e, depth + 1));
        }
      case YAML_MAPPING_START_EVENT:
        n.kind = YamlNode::Kind::kMapping;
        for (;;) {
          Event key;
          next(key);
          if (key.e.type == YAML_MAPPING_END_EVENT) return n;
          if (key.e.type != YAML_SCALAR_EVENT) {
            throw ConfigError(name, line_of(key.e), "", "mapping keys must be plain scalars");
          }
          std::string k(reinterpret_cast<const char*>(key.e.data.scalar.value), key.e.data.scalar.length);
          for (const auto& [existing, _] : n.map) {
            if (existing == k) throw ConfigError(name, line_of(key.e), k, "duplicate key");
          }
          Event value;
          next(value);
          YamlNode v = node(value.e, depth + 1);
          // A key with an empty value ("kp:") is a scalar "" on the key's line.
          if (v.kind == YamlNode::Kind::kScalar && v.scalar.empty()) v.line = line_of(key.e);
          v.key_line = line_of(key.e);
          n.map.emplace_back(std::move(k), std::move(v));
        }
      case YAML_ALIAS_EVENT:
        throw ConfigError(name, line_of(first), "", "YAML aliases are not supported in configuration");
      default:
        throw ConfigError(name, line_of(first), "", "unexpected YAML event");
    }
  }

  YamlNode document() {
    Event ev;
    next(ev);  // STREAM_START
    Event doc;
    next(doc);
    if (doc.e.type == YAML_STREAM_END_EVENT) throw ConfigError(name, 0, "", "empty file: expected a mapping");
    Event root;
    next(root);
    if (root.e.type == YAML_SCALAR_EVENT || root.e.type == YAML_SEQUENCE_START_EVENT ||
        root.e.type == YAML_MAPPING_START_EVENT) {
      if (root.e.type == YAML_SCALAR_EVENT && root.e.data.scalar.length == 0) {
        throw ConfigError(name, 0, "", "empty file: expected a mapping");
      }
    }
    YamlNode n = node(root.e, 0);
    Event end;
    next(end);  // DOCUMENT_END
    Event more;
    next(more);
    if (more.e.type != YAML_STREAM_END_EVENT) {
      throw ConfigError(name, line_of(more.e), "", "more than one YAML document in the file");
    }
    return n;
  }
};

}  // namespace

YamlNode parse_yaml_string(const std::string& text, const std::string& name) {
  Parser p(name);
  yaml_parser_set_input_string(&p.parser, reinterpret_cast<const unsigned char*>(text.data()), text.size());
  return p.document();
}

YamlNode parse_yaml_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) {
    throw ConfigError(path, 0, "", "not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, 0, "", "cannot open file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ConfigError(path, 0, "", "error while reading file");
  return parse_yaml_string(ss.str(), path);
}

}  // namespace valved
