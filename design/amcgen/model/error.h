#pragma once
// Errors that the command line maps to exit status 2: bad input, named by file, line and key.
#include <stdexcept>
#include <string>

namespace amcgen {

/// An input file (spec, system, scenario) is malformed or violates a constraint.
/// what() reads "FILE:LINE: KEY: MESSAGE" so a user can jump to the offending value.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, std::string key, const std::string& message)
      : std::runtime_error(file + ":" + std::to_string(line) + ": " + key + ": " + message),
        file_(std::move(file)), line_(line), key_(std::move(key)) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }  ///< 1-based; 0 when the whole file is at fault
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
};

}  // namespace amcgen
