// libFuzzer harness: the robot configuration loader (libs/config, spec/interfaces.md) on
// arbitrary file text. Beyond "no crash, no UB, no hang", it checks what the loader promises:
// - bad input is refused with ConfigError only (the CLI's exit 2): any other exception
//   escaping (a raw yaml-cpp or standard one) ends the run as a crash;
// - an accepted configuration passes validate(), and config_to_yaml() writes it so that it
//   reads back to the same configuration (compared through its YAML, which holds every key).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "canefollow/config/config_yaml.hpp"

namespace {

void check(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "config_fuzzer: broken: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  canefollow::Config cfg;
  try {
    cfg = canefollow::config_from_yaml_string(yaml);
  } catch (const canefollow::ConfigError&) {
    return 0;  // refused, with the one-line message the CLI prints
  }
  try {
    canefollow::validate(cfg);
  } catch (const canefollow::ConfigError& e) {
    std::fprintf(stderr, "config_fuzzer: accepted, then refused by validate(): %s\n", e.what());
    std::abort();
  }
  const std::string written = canefollow::config_to_yaml(cfg);
  canefollow::Config back;
  try {
    back = canefollow::config_from_yaml_string(written);
  } catch (const canefollow::ConfigError& e) {
    std::fprintf(stderr, "config_fuzzer: config_to_yaml() output refused: %s\n", e.what());
    std::abort();
  }
  check(canefollow::config_to_yaml(back) == written, "config_to_yaml() does not read back");
  return 0;
}
