// A small, strict command-line parser for the visualloc sub-commands.
//
// Options are `--name value` or `--name=value`; flags are `--name`. An
// unknown option, a missing value or a missing required option is an error
// (CliError) with a message that names it; `--help` is reported by help().
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace visualloc::cli {

struct CliError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string name;         // without the leading dashes
  bool takes_value = true;  // false: a flag
  bool repeatable = false;
  std::string help;
  std::string value_name = "VALUE";
};

class Args {
 public:
  // argv[0] is the sub-command's name. Throws CliError on bad usage.
  Args(const std::string& usage, const std::vector<OptionSpec>& specs, int argc, char** argv);

  bool help() const { return help_; }
  std::string helpText() const;

  bool has(const std::string& name) const;
  // The value of an option given once; `fallback` when absent.
  std::string get(const std::string& name, const std::string& fallback = "") const;
  // Throws CliError naming the option when it is absent.
  std::string required(const std::string& name) const;
  std::vector<std::string> all(const std::string& name) const;
  // Numbers: throws CliError naming the option when the value is not one.
  double getDouble(const std::string& name, double fallback) const;
  long long getInt(const std::string& name, long long fallback) const;

  const std::vector<std::string>& positional() const { return positional_; }

 private:
  std::string usage_;
  std::vector<OptionSpec> specs_;
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positional_;
  bool help_ = false;
};

}  // namespace visualloc::cli
