#include "cli_args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace visualloc::cli {

Args::Args(const std::string& usage, const std::vector<OptionSpec>& specs, int argc, char** argv)
    : usage_(usage), specs_(specs) {
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      help_ = true;
      continue;
    }
    if (a.rfind("--", 0) != 0 || a == "--") {
      positional_.push_back(a);
      continue;
    }
    std::string name = a.substr(2), value;
    bool has_inline = false;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_inline = true;
    }
    const OptionSpec* spec = nullptr;
    for (const auto& s : specs_)
      if (s.name == name) spec = &s;
    if (!spec) throw CliError("unknown option --" + name + " (see --help)");
    if (spec->takes_value) {
      if (!has_inline) {
        if (i + 1 >= argc) throw CliError("option --" + name + " needs a value");
        value = argv[++i];
      }
    } else if (has_inline) {
      throw CliError("option --" + name + " takes no value");
    }
    auto& slot = values_[name];
    if (!slot.empty() && !spec->repeatable) throw CliError("option --" + name + " given twice");
    slot.push_back(value);
  }
}

std::string Args::helpText() const {
  std::ostringstream out;
  out << "usage: " << usage_ << "\n";
  if (!specs_.empty()) out << "options:\n";
  for (const auto& s : specs_) {
    std::string left = "  --" + s.name + (s.takes_value ? " " + s.value_name : "");
    if (left.size() < 28) left.resize(28, ' ');
    out << left << " " << s.help << (s.repeatable ? " (repeatable)" : "") << "\n";
  }
  out << "  --help                     this text\n";
  return out.str();
}

bool Args::has(const std::string& name) const { return values_.count(name) > 0; }

std::string Args::get(const std::string& name, const std::string& fallback) const {
  const auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second.front();
}

std::string Args::required(const std::string& name) const {
  if (!has(name)) throw CliError("missing required option --" + name + " (see --help)");
  return get(name);
}

std::vector<std::string> Args::all(const std::string& name) const {
  const auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

double Args::getDouble(const std::string& name, double fallback) const {
  if (!has(name)) return fallback;
  const std::string v = get(name);
  char* end = nullptr;
  errno = 0;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || errno != 0 || !std::isfinite(d))
    throw CliError("option --" + name + ": '" + v + "' is not a finite number");
  return d;
}

long long Args::getInt(const std::string& name, long long fallback) const {
  if (!has(name)) return fallback;
  const std::string v = get(name);
  char* end = nullptr;
  errno = 0;
  const long long n = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || errno != 0)
    throw CliError("option --" + name + ": '" + v + "' is not an integer");
  return n;
}

}  // namespace visualloc::cli
