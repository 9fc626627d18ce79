#pragma once
// Helpers of the end-to-end tests: running the `canefollow` program, reading the CSV files of
// a trial and a JSON value for summary.json and detect --json (spec/interfaces.md), read
// with nlohmann-json.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#ifndef CANEFOLLOW_SOURCE_DIR
#error "CANEFOLLOW_SOURCE_DIR must be defined (cf_test does)"
#endif
#ifndef CANEFOLLOW_TEST_TMP
#error "CANEFOLLOW_TEST_TMP must be defined (apps/canefollow/CMakeLists.txt does)"
#endif

namespace canefollow::e2e {

/// A new empty folder for one test process. CTest runs every test case as its own process,
/// several at once (ctest -j), so the folder carries the process id: two cases of one suite
/// never share or delete each other's files.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(CANEFOLLOW_TEST_TMP) / (name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + p.string());
}

/// The lines of a text, without their line ends, empty lines dropped.
inline std::vector<std::string> nonempty_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty()) out.push_back(line);
  }
  return out;
}

struct RunResult {
  int status = -1;  // the exit status, or -1 when the program did not exit normally
  std::string out, err;
};

#ifdef CANEFOLLOW_BIN
/// Runs `canefollow ARGS` (ARGS already shell-quoted where needed) in `dir`, capturing its
/// standard output and error into files of that folder. `prefix` goes before the program
/// (e.g. "timeout 20 ").
inline RunResult run_canefollow(const std::string& args, const std::filesystem::path& dir,
                                const std::string& prefix = "") {
  const std::filesystem::path out = dir / "stdout.txt";
  const std::filesystem::path err = dir / "stderr.txt";
  const std::string cmd = "cd '" + dir.string() + "' && " + prefix + "'" +
                          std::string(CANEFOLLOW_BIN) + "' " + args + " >'" + out.string() +
                          "' 2>'" + err.string() + "' </dev/null";
  const int raw = std::system(cmd.c_str());
  RunResult r;
  r.status = (raw != -1 && WIFEXITED(raw)) ? WEXITSTATUS(raw) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}
#endif

/// A CSV file with a header row (no quoting: the project's files have none).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  static std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream in(line);
    while (std::getline(in, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    return cells;
  }

  static Csv load(const std::filesystem::path& p) {
    Csv csv;
    const std::vector<std::string> lines = nonempty_lines(read_text(p));
    if (lines.empty()) throw std::runtime_error(p.string() + " is empty");
    csv.header = split(lines[0]);
    for (std::size_t i = 1; i < lines.size(); ++i) csv.rows.push_back(split(lines[i]));
    return csv;
  }

  bool has(const std::string& name) const {
    for (const std::string& h : header)
      if (h == name) return true;
    return false;
  }
  std::size_t col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw std::runtime_error("no column " + name);
  }
  const std::string& cell(std::size_t row, const std::string& name) const {
    return rows.at(row).at(col(name));
  }
  double num(std::size_t row, const std::string& name) const {
    return std::strtod(cell(row, name).c_str(), nullptr);  // "nan" reads as NaN
  }
  std::vector<double> column(const std::string& name) const {
    const std::size_t c = col(name);
    std::vector<double> out;
    out.reserve(rows.size());
    for (const auto& r : rows) out.push_back(std::strtod(r.at(c).c_str(), nullptr));
    return out;
  }
  std::vector<std::string> text_column(const std::string& name) const {
    const std::size_t c = col(name);
    std::vector<std::string> out;
    out.reserve(rows.size());
    for (const auto& r : rows) out.push_back(r.at(c));
    return out;
  }
};

/// A JSON value: enough of JSON for summary.json and detect --json.
struct Json {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  Type type = Type::kNull;
  bool boolean = false;
  double number = 0.0;
  std::string text;
  std::vector<Json> items;
  std::map<std::string, Json> members;

  bool has(const std::string& key) const { return type == Type::kObject && members.count(key) > 0; }
  const Json& operator[](const std::string& key) const {
    if (!has(key)) throw std::runtime_error("no JSON key " + key);
    return members.at(key);
  }

  /// A canonical text (keys sorted, numbers %.17g) for comparing two values.
  std::string dump() const {
    switch (type) {
      case Type::kNull:
        return "null";
      case Type::kBool:
        return boolean ? "true" : "false";
      case Type::kNumber: {
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.17g", number);
        return buf;
      }
      case Type::kString:
        return "\"" + text + "\"";
      case Type::kArray: {
        std::string s = "[";
        for (std::size_t i = 0; i < items.size(); ++i) s += (i ? "," : "") + items[i].dump();
        return s + "]";
      }
      case Type::kObject: {
        std::string s = "{";
        bool first = true;
        for (const auto& [k, v] : members) {
          s += (first ? "\"" : ",\"") + k + "\":" + v.dump();
          first = false;
        }
        return s + "}";
      }
    }
    return "";
  }

  /// Parses `s` with nlohmann-json; std::runtime_error for text that is not JSON.
  static Json parse(const std::string& s) {
    try {
      return from(nlohmann::json::parse(s));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(std::string("JSON: ") + e.what());
    }
  }

 private:
  static Json from(const nlohmann::json& j) {
    Json v;
    if (j.is_boolean()) {
      v.type = Type::kBool;
      v.boolean = j.get<bool>();
    } else if (j.is_number()) {
      v.type = Type::kNumber;
      v.number = j.get<double>();
    } else if (j.is_string()) {
      v.type = Type::kString;
      v.text = j.get<std::string>();
    } else if (j.is_array()) {
      v.type = Type::kArray;
      for (const nlohmann::json& x : j) v.items.push_back(from(x));
    } else if (j.is_object()) {
      v.type = Type::kObject;
      for (const auto& [k, x] : j.items()) v.members[k] = from(x);
    }
    return v;
  }
};

}  // namespace canefollow::e2e
