#pragma once
// A study file's TOML, read with errors that name the file, line, column and key
// (private to src/study/).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"

namespace sprintsim::study {

class Reader {
public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void fail(const toml::node* n, const std::string& msg) const {
    std::ostringstream m;
    m << file_;
    if (n && n->source().begin.line > 0) m << ":" << n->source().begin.line << ":" << n->source().begin.column;
    m << ": " << msg;
    throw InputError(m.str());
  }
  [[noreturn]] void fail_at(const toml::source_region& r, const std::string& msg) const {
    std::ostringstream m;
    m << file_;
    if (r.begin.line > 0) m << ":" << r.begin.line << ":" << r.begin.column;
    m << ": " << msg;
    throw InputError(m.str());
  }
  /// Unknown keys are errors naming the nearest valid key.
  void check_keys(const toml::table& t, const std::string& section, const std::vector<std::string>& allowed) const {
    for (auto&& [k, v] : t) {
      const std::string key(k.str());
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      const std::string hint = text::nearest(key, allowed);
      (void)v;
      fail_at(k.source(), "unknown key " + text::quote_token(section.empty() ? key : section + "." + key) +
                   (hint.empty() ? std::string() : " (did you mean '" + (section.empty() ? hint : section + "." + hint) + "'?)"));
    }
  }
  const toml::table* table(const toml::table& t, const std::string& key, const std::string& where) const {
    const toml::node* n = t.get(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail(n, "'" + where + "' must be a table, found " + type_name(*n));
    return n->as_table();
  }
  double number(const toml::table& t, const std::string& key, const std::string& where, double def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) return *v;
    fail(n, "'" + where + "' must be a number, found " + type_name(*n));
  }
  int integer(const toml::table& t, const std::string& key, const std::string& where, int def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    if (n->is_integer()) return static_cast<int>(*n->value<int64_t>());
    fail(n, "'" + where + "' must be an integer, found " + type_name(*n));
  }
  bool boolean(const toml::table& t, const std::string& key, const std::string& where, bool def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    if (n->is_boolean()) return *n->value<bool>();
    fail(n, "'" + where + "' must be true or false, found " + type_name(*n));
  }
  std::string string(const toml::table& t, const std::string& key, const std::string& where, const std::string& def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    if (n->is_string()) return *n->value<std::string>();
    fail(n, "'" + where + "' must be a string, found " + type_name(*n));
  }
  std::vector<std::string> strings(const toml::table& t, const std::string& key, const std::string& where,
                                   const std::vector<std::string>& def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    if (!n->is_array()) fail(n, "'" + where + "' must be an array of strings, found " + type_name(*n));
    std::vector<std::string> out;
    for (const auto& e : *n->as_array()) {
      if (!e.is_string()) fail(&e, "'" + where + "' must hold strings, found " + type_name(e));
      out.push_back(*e.value<std::string>());
      check_plain(e, where, out.back());
    }
    return out;
  }
  // One node, checked: a finite number; an integer that fits an int; a boolean; a string; strings.
  double as_number(const toml::node& n, const std::string& where) const {
    const auto v = n.value<double>();
    if (!v || !(n.is_floating_point() || n.is_integer())) fail(&n, "'" + where + "' must be a number, found " + type_name(n));
    if (!std::isfinite(*v)) fail(&n, "'" + where + "' must be a finite number, found " + text::format_number(*v));
    return *v;
  }
  int as_integer(const toml::node& n, const std::string& where) const {
    if (!n.is_integer()) fail(&n, "'" + where + "' must be an integer, found " + type_name(n));
    const int64_t v = *n.value<int64_t>();
    if (v > 1000000000 || v < -1000000000) fail(&n, "'" + where + "' = " + std::to_string(v) + " is out of range");
    return static_cast<int>(v);
  }
  bool as_boolean(const toml::node& n, const std::string& where) const {
    if (!n.is_boolean()) fail(&n, "'" + where + "' must be true or false, found " + type_name(n));
    return *n.value<bool>();
  }
  std::string as_string(const toml::node& n, const std::string& where) const {
    if (!n.is_string()) fail(&n, "'" + where + "' must be a string, found " + type_name(n));
    std::string v = *n.value<std::string>();
    check_plain(n, where, v);
    return v;
  }
  /// Names, paths and choices hold no control characters (a NUL ended a path early; a line
  /// break split a name in every message and file).
  void check_plain(const toml::node& n, const std::string& where, const std::string& v) const {
    for (char c : v)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F)
        fail(&n, "'" + where + "' holds a control character (a line break, tab or NUL), expected plain text");
  }
  std::vector<std::string> as_strings(const toml::node& n, const std::string& where) const {
    if (!n.is_array()) fail(&n, "'" + where + "' must be an array of strings, found " + type_name(n));
    std::vector<std::string> out;
    for (const auto& e : *n.as_array()) {
      if (!e.is_string()) fail(&e, "'" + where + "' must hold strings, found " + type_name(e));
      out.push_back(*e.value<std::string>());
    }
    return out;
  }
  static std::string type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a number";
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::array: return "an array";
      case toml::node_type::table: return "a table";
      default: return "a date/time";
    }
  }

private:
  std::string file_;
};

}  // namespace sprintsim::study
