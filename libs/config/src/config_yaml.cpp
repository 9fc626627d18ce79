// Reading and writing the configuration file: one YAML document, loaded on top of
// default_config() with the parameter table (config_params.cpp) and validated; written back
// with every key and its documentation.
#include "canefollow/config/config_yaml.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "canefollow/config/calibration_files.hpp"
#include "config_params.hpp"

namespace canefollow {

namespace {

using namespace config_detail;

ValidatedConfig config_from_node(const YAML::Node& root) {
  Config cfg = default_config();
  if (!root.IsDefined() || root.IsNull()) return validate(cfg);  // an empty file: the defaults
  std::set<std::string> seen;
  load_map(root_table(), root, cfg, "", "", seen);
  return validate(cfg);
}

/// The one YAML document of a file (none: a null node, the defaults).
YAML::Node load_one_document(const std::string& text, const std::string& source) {
  try {
    return load_single_yaml_document(text, source);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::runtime_error& e) {
    fail(e.what());
  }
}

std::string parse_error(const YAML::ParserException& e) {
  return "line " + std::to_string(e.mark.line + 1) + ", column " +
         std::to_string(e.mark.column + 1) + ": not valid YAML: " + e.msg;
}

// Where each document of a YAML stream starts; ignores the rest of the events.
class DocumentStarts : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
  std::vector<YAML::Mark> starts;
};

// The number of documents in `text`. Not YAML::LoadAll: yaml-cpp 0.7 loops for ever there,
// allocating, on a document that starts with a stray `,` (jbeder/yaml-cpp#1040; found by
// fuzz/config_fuzzer.cpp). A document that starts where the previous one did has consumed
// nothing: that is the bug, and the text is not valid YAML there.
std::size_t count_yaml_documents(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts docs;
  while (parser.HandleNextDocument(docs)) {
    const std::size_t n = docs.starts.size();
    if (n >= 2 && docs.starts[n - 1].pos == docs.starts[n - 2].pos) {
      throw YAML::ParserException(docs.starts[n - 1], "unexpected token (nothing parsed)");
    }
  }
  return docs.starts.size();
}

}  // namespace

ValidatedConfig config_from_yaml_string(const std::string& yaml) {
  const YAML::Node root = load_one_document(yaml, "");
  try {
    return config_from_node(root);
  } catch (const YAML::Exception& e) {
    fail(std::string("cannot read the YAML: ") + e.what());
  }
}

std::string read_input_file(const std::string& path) {
  namespace fs = std::filesystem;
  const std::string name = "cannot read '" + path + "': ";
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (st.type() == fs::file_type::not_found) throw std::runtime_error(name + "no such file");
  if (ec) throw std::runtime_error(name + ec.message());
  if (st.type() == fs::file_type::directory) throw std::runtime_error(name + "it is a directory");
  if (st.type() != fs::file_type::regular) {
    // Opening a FIFO blocks until a writer comes; a device may never end.
    const char* kind = st.type() == fs::file_type::fifo        ? "a FIFO"
                       : st.type() == fs::file_type::character ? "a character device"
                       : st.type() == fs::file_type::block     ? "a block device"
                       : st.type() == fs::file_type::socket    ? "a socket"
                                                               : "not a regular file";
    throw std::runtime_error(name + "not a regular file (" + kind + ")");
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > kMaxInputFileBytes) {
    throw std::runtime_error(name + std::to_string(size) + " bytes; allowed: at most " +
                             std::to_string(kMaxInputFileBytes) + " bytes (1 MiB)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(name + std::strerror(errno));
  // Read at most one byte past the limit: the file may grow after the size check.
  std::string text(static_cast<std::size_t>(kMaxInputFileBytes) + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw std::runtime_error(name + std::strerror(errno));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxInputFileBytes) {
    throw std::runtime_error(name + "more than " + std::to_string(kMaxInputFileBytes) +
                             " bytes; allowed: at most 1 MiB");
  }
  return text;
}

YAML::Node load_single_yaml_document(const std::string& text, const std::string& source) {
  const std::string where = source.empty() ? std::string() : source + ": ";
  std::vector<YAML::Node> docs;
  try {
    const std::size_t n_docs = count_yaml_documents(text);
    if (n_docs > 1) {
      throw std::runtime_error(where + "the file holds " + std::to_string(n_docs) +
                               " YAML documents (separated by ---); allowed: one");
    }
    if (n_docs == 1) docs.push_back(YAML::Load(text));
  } catch (const YAML::ParserException& e) {
    throw std::runtime_error(where + parse_error(e));
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(where + "not valid YAML: " + e.what());
  }
  if (docs.empty()) return YAML::Node();
  // No key twice in one map, at any depth (yaml-cpp keeps both; a lookup sees the first). An
  // explicit stack: the nesting depth is the file's.
  std::vector<std::pair<YAML::Node, std::string>> pending{{docs.front(), ""}};
  while (!pending.empty()) {
    const auto [n, path] = pending.back();
    pending.pop_back();
    if (n.IsSequence()) {
      for (std::size_t i = 0; i < n.size(); ++i) {
        pending.emplace_back(n[i], path + "[" + std::to_string(i) + "]");
      }
    } else if (n.IsMap()) {
      std::set<std::string> keys;
      for (const auto& kv : n) {
        if (!kv.first.IsScalar()) continue;
        const std::string key = (path.empty() ? "" : path + ".") + kv.first.Scalar();
        if (!keys.insert(kv.first.Scalar()).second) {
          throw std::runtime_error(where + "line " + std::to_string(kv.first.Mark().line + 1) +
                                   ": duplicate key '" + key + "' (a key appears once in a map)");
        }
        pending.emplace_back(kv.second, key);
      }
    }
  }
  return docs.front();
}

ValidatedConfig load_config(const std::string& path) {
  std::string text;
  try {
    text = read_input_file(path);
  } catch (const std::runtime_error& e) {
    fail(e.what());
  }
  const YAML::Node root = load_one_document(text, path);
  // cameras[].calibration files are relative to this file's folder.
  const ConfigFolderScope folder(std::filesystem::path(path).parent_path());
  try {
    return config_from_node(root);
  } catch (const YAML::Exception& e) {
    fail(path + ": cannot read the YAML: " + e.what());
  }
}

std::string config_to_yaml(const Config& cfg) {
  YAML::Emitter out;
  out << YAML::Comment("canefollow robot configuration (docs/configuration.md).") << YAML::Newline
      << YAML::Comment("A file may give any subset of these keys; the others keep their defaults.")
      << YAML::Newline
      << YAML::Comment(
             "A `cameras` list replaces the default cameras; each camera gives every key.")
      << YAML::Newline;
  out << YAML::BeginMap;
  emit_map(root_table(), out, cfg, root_notes(), true);
  out << YAML::EndMap;
  if (!out.good()) throw std::logic_error("config_to_yaml: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

}  // namespace canefollow
