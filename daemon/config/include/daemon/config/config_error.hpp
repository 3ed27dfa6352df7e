#pragma once
/// The one exception family of set-up and configuration. Its message always reads
/// "FILE:LINE: KEY.PATH: what was expected, got what was found", so a user can go straight to
/// the mistake. Never thrown from the control cycle.

#include <stdexcept>
#include <string>

namespace valved {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, std::string key, const std::string& what)
      : std::runtime_error(compose(file, line, key, what)),
        file_(std::move(file)),
        line_(line),
        key_(std::move(key)) {}

  const std::string& file() const noexcept { return file_; }
  /// 1-based line; 0 when the error concerns the whole file.
  int line() const noexcept { return line_; }
  /// Dotted key path, e.g. "control.kp"; empty for file-level errors.
  const std::string& key() const noexcept { return key_; }

 private:
  static std::string compose(const std::string& file, int line, const std::string& key,
                             const std::string& what) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    s += ": ";
    if (!key.empty()) s += key + ": ";
    return s + what;
  }

  std::string file_;
  int line_;
  std::string key_;
};

}  // namespace valved
