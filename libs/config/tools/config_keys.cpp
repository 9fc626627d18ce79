// cf_config_keys: the configuration key reference.
//   cf_config_keys                     prints the key table (Markdown)
//   cf_config_keys --yaml              prints the default configuration
//   cf_config_keys --update-docs FILE  rewrites the table between the KEYS markers of FILE
//                                      (docs/configuration.md)
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "canefollow/config/config_yaml.hpp"

namespace {

constexpr const char* kBegin = "<!-- keys:begin (cf_config_keys) -->\n";
constexpr const char* kEnd = "<!-- keys:end -->";

int update_docs(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    std::cerr << "cf_config_keys: cannot read '" << path << "'\n";
    return 2;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  std::string doc = ss.str();
  const auto b = doc.find(kBegin);
  const auto e = doc.find(kEnd);
  if (b == std::string::npos || e == std::string::npos || e < b) {
    std::cerr << "cf_config_keys: '" << path << "' has no " << kBegin << "... " << kEnd
              << " block\n";
    return 2;
  }
  const std::size_t start = b + std::string(kBegin).size();
  doc.replace(start, e - start, canefollow::describe_config_keys());
  std::ofstream out(path);
  out << doc;
  return out ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string arg = argc > 1 ? argv[1] : "";
  if (arg == "--yaml") {
    std::cout << canefollow::config_to_yaml(canefollow::default_config());
    return 0;
  }
  if (arg == "--update-docs" && argc > 2) return update_docs(argv[2]);
  if (!arg.empty()) {
    std::cerr << "usage: cf_config_keys [--yaml | --update-docs FILE]\n";
    return 2;
  }
  std::cout << canefollow::describe_config_keys();
  return 0;
}
