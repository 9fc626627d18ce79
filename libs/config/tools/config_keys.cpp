// Prints the configuration key table (Markdown), or with --yaml the default configuration.
// docs/configuration.md embeds the table between its KEYS markers.
#include <cstring>
#include <iostream>

#include "canefollow/config/config_yaml.hpp"

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--yaml") == 0) {
    std::cout << canefollow::config_to_yaml(canefollow::default_config());
  } else {
    std::cout << canefollow::describe_config_keys();
  }
  return 0;
}
