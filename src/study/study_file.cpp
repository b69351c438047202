#include "sprintsim/study/study.hpp"

#include <cmath>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "schema.hpp"
#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"

namespace sprintsim::study {

namespace {

/// The tables a study may hold and, for each, the keys of the schema directly under it.
std::vector<std::string> keys_of(const std::string& section) {
  std::vector<std::string> out;
  for (const auto& f : fields()) {
    const std::string s = f.key;
    if (s.rfind(section + ".", 0) == 0 && s.find('.', section.size() + 1) == std::string::npos)
      out.push_back(s.substr(section.size() + 1));
  }
  return out;
}

/// Reads every schema key of `section` present in table t (`where`: the section as messages name it).
void read_section(const Reader& R, const toml::table& t, const std::string& section, const std::string& where,
                  Study& st, StudyTrial& tr) {
  R.check_keys(t, where, keys_of(section));
  for (const auto& f : fields()) {
    const std::string key = f.key;
    if (key.rfind(section + ".", 0) != 0 || key.find('.', section.size() + 1) != std::string::npos) continue;
    if (const toml::node* n = t.get(key.substr(section.size() + 1))) f.read(R, *n, where + key.substr(section.size()), st, tr);
  }
}

const toml::table* table_of(const Reader& R, const toml::table& t, const std::string& key, const std::string& where) {
  return R.table(t, key, where);
}

void apply_override(toml::table& root, const std::string& ov, const std::string& file) {
  for (char c : ov)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F)
      throw InputError("override " + text::quote_token(ov) + ": holds a control character (a line break?), expected one "
                       "KEY=VALUE per --set");
  const auto eq = ov.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("override '" + ov + "': expected KEY=VALUE (e.g. solver.max_iterations=50)");
  const std::string path = text::trim(ov.substr(0, eq)), value = text::trim(ov.substr(eq + 1));
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    try {
      parsed = toml::parse("v = \"" + value + "\"");  // a bare string
    } catch (const toml::parse_error& e) {
      throw InputError("override '" + ov + "': cannot read the value: " + std::string(e.description()));
    }
  }
  const auto parts = text::split(path, '.');
  toml::node* cur = &root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    if (auto* t = cur->as_table()) {
      if (!t->get(parts[i])) t->insert(parts[i], toml::table{});
      cur = t->get(parts[i]);
    } else if (auto* a = cur->as_array()) {
      char* end = nullptr;
      const long k = std::strtol(parts[i].c_str(), &end, 10);
      if (*end || k < 0 || static_cast<size_t>(k) >= a->size())
        throw InputError("override '" + ov + "': '" + parts[i] + "' is not an index of the " + std::to_string(a->size()) +
                         " entries of " + file);
      cur = a->get(static_cast<size_t>(k));
    } else {
      throw InputError("override '" + ov + "': '" + parts[i] + "' is not a table");
    }
  }
  auto* t = cur->as_table();
  if (!t) throw InputError("override '" + ov + "': the key's parent is not a table");
  t->insert_or_assign(parts.back(), *parsed.get("v"));
}

/// A [[trial]] table: its keys, then what goes together (kinematics xor markers, loads, an
/// explicit window's two ends) and the files named.
StudyTrial read_trial(const Reader& R, const toml::node& node, int k, Study& st) {
  const auto& t = *node.as_table();
  const std::string w = "trial[" + std::to_string(k) + "]";
  StudyTrial s;
  s.name = "trial" + std::to_string(k);
  read_section(R, t, "trial", w, st, s);
  if (s.kinematics.empty() == s.markers.empty())
    R.fail(&node, "'" + w + "' needs exactly one of 'kinematics' (.mot) and 'markers' (.trc)");
  if (s.loads.empty()) R.fail(&node, "'" + w + "' needs 'loads' (an ExternalLoads .xml)");
  if (t.contains("start") != t.contains("end"))
    R.fail(t.get(t.contains("start") ? "start" : "end"), "'" + w + ".start' and '" + w + ".end' go together (an explicit window)");
  if (t.contains("start") && !(s.window_end > s.window_start))
    R.fail(t.get("end"), "'" + w + ".end' = " + std::to_string(s.window_end) + " must be after '" + w + ".start' = " +
                             std::to_string(s.window_start));
  if (!s.emg_muscles.empty() && s.emg.empty())
    R.fail(t.get("emg_muscles"), "'" + w + ".emg_muscles' given without '" + w + ".emg' files");
  for (const auto& f : {s.kinematics, s.markers, s.loads})
    if (!f.empty() && !file_exists(f)) R.fail(&node, "'" + w + "': file " + f + " does not exist");
  for (const auto& f : s.emg)
    if (!file_exists(f)) R.fail(t.get("emg"), "'" + w + ".emg': file " + f + " does not exist");
  return s;
}

/// After every key is read: the solver and the problem from solver.hessian, the moment-row
/// scaling from model.height.
void finish(Study& st) {
  st.options.height = st.height;
  st.solver.hessian = st.hessian == "limited-memory" ? "limited-memory" : "exact";
  st.options.hessian = st.hessian == "limited-memory" ? "differenced" : st.hessian;
}

/// The sections of a study file, in the order format_study writes them.
const std::vector<std::string> kSections = {"model", "contact", "effects.drag", "effects.mtp_spring", "weights", "bounds",
                                            "solver", "output"};

/// Every schema section present in root read into st (and root's trial tables into st.trials).
void read_sections(const Reader& R, const toml::table& root, Study& st) {
  StudyTrial none;
  for (const auto& section : kSections) {
    const auto dot = section.find('.');
    const toml::table* t = dot == std::string::npos ? root.get_as<toml::table>(section) : nullptr;
    if (dot != std::string::npos)
      if (const auto* e = root.get_as<toml::table>(section.substr(0, dot))) t = e->get_as<toml::table>(section.substr(dot + 1));
    if (t) read_section(R, *t, section, section, st, none);
  }
}

}  // namespace

void apply_overrides(Study& st, const std::vector<std::string>& overrides) {
  for (const auto& o : overrides) {
    toml::table root;
    toml::array trials;
    for (size_t k = 0; k < st.trials.size(); ++k) trials.push_back(toml::table{});
    root.insert("trial", trials);
    apply_override(root, o, st.file.empty() ? "the study" : st.file);
    const Reader R("override '" + o + "'");
    R.check_keys(root, "", {"model", "contact", "effects", "trial", "weights", "bounds", "solver", "output"});
    if (const auto* e = root.get_as<toml::table>("effects")) R.check_keys(*e, "effects", {"drag", "mtp_spring"});
    for (const std::string section : {"model", "contact", "weights", "bounds", "solver", "output"})
      if (const auto* n = root.get(section); n && !n->is_table()) R.fail(n, "'" + section + "' must be a table");
    read_sections(R, root, st);
    int k = 0;
    for (const auto& node : *root.get_as<toml::array>("trial")) {
      const auto& t = *node.as_table();
      if (!t.empty()) read_section(R, t, "trial", "trial[" + std::to_string(k) + "]", st, st.trials[static_cast<size_t>(k)]);
      ++k;
    }
    st.text += "\n# override: " + o;
  }
  finish(st);
}

std::string format_study(const Study& study) {
  Study s = study, defaults;
  StudyTrial none, default_trial;
  auto value = [](const Field& f, Study& in, StudyTrial& t) -> std::string {
    const std::string v = f.show(in, t);
    return v == "\"\"" || v == "nan" || v == "{}" ? std::string() : v;
  };
  std::ostringstream o;
  for (const auto& section : kSections) {
    std::ostringstream body;
    for (const auto& f : fields()) {
      const std::string key = f.key;
      if (key.rfind(section + ".", 0) != 0 || key.find('.', section.size() + 1) != std::string::npos) continue;
      const std::string v = value(f, s, none);
      if (v.empty() || (v == "[]" && f.show(defaults, default_trial) == "[]")) continue;
      body << key.substr(section.size() + 1) << " = " << v << "\n";
    }
    if (!body.str().empty()) o << "[" << section << "]\n" << body.str() << "\n";
  }
  for (auto& t : s.trials) {
    o << "[[trial]]\n";
    for (const auto& f : fields()) {
      const std::string key = f.key;
      if (key.rfind("trial.", 0) != 0) continue;
      const std::string v = value(f, s, t);
      if (v.empty() || (v == "[]" && f.show(defaults, default_trial) == "[]")) continue;
      o << key.substr(6) << " = " << v << "\n";
    }
    o << "\n";
  }
  return o.str();
}

Study read_study(const std::string& path, const std::vector<std::string>& overrides) {
  Study st;
  st.file = path;
  const auto slash = path.find_last_of('/');
  st.directory = slash == std::string::npos ? "." : path.substr(0, slash);
  st.output = resolve_path(st.directory, st.output);
  st.text = text::read_file(path, "study file");
  toml::table root;
  try {
    root = toml::parse(st.text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << path << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw InputError(m.str());
  }
  for (const auto& o : overrides) {
    apply_override(root, o, path);
    st.text += "\n# override: " + o;
  }
  Reader R(path);
  R.check_keys(root, "", {"model", "contact", "effects", "trial", "weights", "bounds", "solver", "output"});
  StudyTrial none;
  const toml::table* m = table_of(R, root, "model", "model");
  if (!m) R.fail(nullptr, "missing table [model] (with file = \"MODEL.osim\")");
  read_section(R, *m, "model", "model", st, none);
  if (st.model.empty()) R.fail(m, "missing key 'model.file'");
  for (const char* section : {"contact", "weights", "bounds", "solver", "output"})
    if (const auto* t = table_of(R, root, section, section)) read_section(R, *t, section, section, st, none);
  if (const auto* e = table_of(R, root, "effects", "effects")) {
    R.check_keys(*e, "effects", {"drag", "mtp_spring"});
    for (const char* name : {"drag", "mtp_spring"}) {
      const std::string section = std::string("effects.") + name;
      if (const auto* t = table_of(R, *e, name, section)) read_section(R, *t, section, section, st, none);
    }
  }
  finish(st);
  const toml::node* tn = root.get("trial");
  if (!tn) R.fail(nullptr, "no trials: add at least one [[trial]] table with kinematics (or markers) and loads");
  if (!tn->is_array_of_tables()) R.fail(tn, "'trial' must be an array of tables ([[trial]])");
  int k = 0;
  for (const auto& node : *tn->as_array()) st.trials.push_back(read_trial(R, node, k++, st));
  std::set<std::string> names;
  for (const auto& t : st.trials)
    if (!names.insert(t.name).second) R.fail(tn, "two trials are named '" + t.name + "'");
  return st;
}

}  // namespace sprintsim::study
