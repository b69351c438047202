#include "sprintsim/trial/external_loads.hpp"

#include <tinyxml2.h>


#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"

namespace sprintsim::trial {

namespace {
std::string text_of(const tinyxml2::XMLElement* e, const char* tag) {
  const auto* c = e->FirstChildElement(tag);
  return c && c->GetText() ? text::trim(c->GetText()) : "";
}
std::string folder_of(const std::string& path) {
  const auto p = path.find_last_of('/');
  return p == std::string::npos ? "" : path.substr(0, p + 1);
}
}  // namespace

ExternalLoadsSpec read_external_loads(const std::string& path) {
  tinyxml2::XMLDocument doc;
  const std::string content = text::read_file(path);  // a regular file only, "cannot open the file"
  const auto rc = doc.Parse(content.c_str(), content.size());
  if (rc != tinyxml2::XML_SUCCESS)
    throw InputError(where(path, doc.ErrorLineNum()) + ": malformed XML (" + doc.ErrorName() +
                     "), expected an OpenSim ExternalLoads document");
  const auto* root = doc.RootElement();
  const auto* el = root ? root->FirstChildElement("ExternalLoads") : nullptr;
  if (!el && root && std::string(root->Name()) == "ExternalLoads") el = root;
  if (!el) throw InputError(where(path, root ? root->GetLineNum() : 1) + ": no <ExternalLoads> element");
  ExternalLoadsSpec s;
  s.file = path;
  for (const char* tag : {"datafile", "objects", "lowpass_cutoff_frequency_for_load_kinematics"}) {
    const auto* first = el->FirstChildElement(tag);
    if (first && first->NextSiblingElement(tag))
      throw InputError(where(path, first->NextSiblingElement(tag)->GetLineNum()) + ": a second <" + tag +
                       "> (the first is on line " + std::to_string(first->GetLineNum()) + "), expected one");
  }
  const std::string df = text_of(el, "datafile");
  if (!df.empty()) s.datafile = df[0] == '/' ? df : folder_of(path) + df;
  const std::string cut = text_of(el, "lowpass_cutoff_frequency_for_load_kinematics");
  if (!cut.empty()) s.load_kinematics_cutoff = text::parse_finite(cut, path, "lowpass_cutoff_frequency_for_load_kinematics");
  const auto* objs = el->FirstChildElement("objects");
  for (const auto* f = objs ? objs->FirstChildElement("ExternalForce") : nullptr; f;
       f = f->NextSiblingElement("ExternalForce")) {
    ExternalForceSpec e;
    e.line = f->GetLineNum();
    e.name = f->Attribute("name") ? f->Attribute("name") : "";
    e.body = text_of(f, "applied_to_body");
    if (e.body.empty()) e.body = text::trim(text_of(f, "socket_applied_to_body"));
    const auto pos = e.body.find_last_of('/');
    if (pos != std::string::npos) e.body = e.body.substr(pos + 1);
    for (const char* tag : {"force_expressed_in_body", "point_expressed_in_body"}) {
      std::string fr = text_of(f, tag);
      if (fr.empty()) fr = "ground";
      if (fr != "ground")
        throw InputError(where(path, f->GetLineNum()) + ": ExternalForce '" + e.name + "' has <" + tag + "> " + fr +
                         "; sprintsim expects GRF expressed in ground");
    }
    e.force_identifier = text_of(f, "force_identifier");
    e.point_identifier = text_of(f, "point_identifier");
    e.torque_identifier = text_of(f, "torque_identifier");
    if (e.body.empty() || e.force_identifier.empty() || e.point_identifier.empty())
      throw InputError(where(path, f->GetLineNum()) + ": ExternalForce '" + e.name +
                       "' needs <applied_to_body>, <force_identifier> and <point_identifier>");
    for (const auto& other : s.forces) {
      if (other.name == e.name)
        throw InputError(where(path, e.line) + ": a second ExternalForce " + text::quote_token(e.name) + " (the first is on line " +
                         std::to_string(other.line) + "), expected unique names");
      if (other.force_identifier == e.force_identifier)
        throw InputError(where(path, e.line) + ": ExternalForce " + text::quote_token(e.name) + " reads the force columns " +
                         text::quote_token(e.force_identifier) + " that " + text::quote_token(other.name) + " on line " +
                         std::to_string(other.line) + " reads too, expected each force once");
    }
    s.forces.push_back(e);
  }
  if (s.forces.empty()) throw InputError(path + ": no <ExternalForce> in <objects>, expected at least one");
  return s;
}

}  // namespace sprintsim::trial
