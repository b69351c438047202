#include "sprintsim/transcription/layout.hpp"

#include <algorithm>
#include <stdexcept>

#include "sprintsim/core/error.hpp"

namespace sprintsim::transcription {

int Layout::add_variables(const std::string& g, std::vector<std::string> e, const std::string& t, int nodes) {
  if (nodes < 1 || e.empty()) throw std::logic_error("Layout: empty variable block '" + g + "'");
  vars_.push_back({g, t, std::move(e), nodes, nvar_});
  nvar_ += nodes * static_cast<int>(vars_.back().elements.size());
  return static_cast<int>(vars_.size()) - 1;
}

int Layout::add_constraints(const std::string& g, std::vector<std::string> e, const std::string& t, int nodes) {
  if (nodes < 1 || e.empty()) throw std::logic_error("Layout: empty constraint block '" + g + "'");
  cons_.push_back({g, t, std::move(e), nodes, ncon_});
  ncon_ += nodes * static_cast<int>(cons_.back().elements.size());
  return static_cast<int>(cons_.size()) - 1;
}

int Layout::find(const std::vector<Block>& blocks, const std::string& what, const std::string& g, const std::string& t,
                 int node, const std::string& e) {
  for (const auto& b : blocks) {
    if (b.group != g || b.trial != t) continue;
    const auto it = std::find(b.elements.begin(), b.elements.end(), e);
    if (it == b.elements.end()) throw InputError(what + " block '" + g + "' has no element '" + e + "'");
    if (node < 0 || node >= b.nodes)
      throw InputError(what + " block '" + g + "' has nodes 0.." + std::to_string(b.nodes - 1) + ", asked for " +
                       std::to_string(node));
    return b.offset + node * static_cast<int>(b.elements.size()) + static_cast<int>(it - b.elements.begin());
  }
  throw InputError("no " + what + " block '" + g + "'" + (t.empty() ? "" : " for " + t));
}

int Layout::variable(const std::string& g, const std::string& t, int node, const std::string& e) const {
  return find(vars_, "variable", g, t, node, e);
}
int Layout::constraint(const std::string& g, const std::string& t, int node, const std::string& e) const {
  return find(cons_, "constraint", g, t, node, e);
}

std::string Layout::name(const std::vector<Block>& blocks, int index, int total, const char* what) {
  if (index < 0 || index >= total)
    throw std::out_of_range(std::string("Layout: ") + what + " index " + std::to_string(index) + " of " + std::to_string(total));
  for (const auto& b : blocks) {
    const int size = b.nodes * static_cast<int>(b.elements.size());
    if (index < b.offset || index >= b.offset + size) continue;
    const int local = index - b.offset, ne = static_cast<int>(b.elements.size());
    std::string n = b.group + "[" + b.elements[static_cast<size_t>(local % ne)] + "]";
    if (!b.trial.empty() || b.nodes > 1) n += "@" + (b.trial.empty() ? std::string("shared") : b.trial);
    if (b.nodes > 1) n += ".node" + std::to_string(local / ne);
    return n;
  }
  throw std::logic_error("Layout: index not covered by any block");
}

std::string Layout::variable_name(int i) const { return name(vars_, i, nvar_, "variable"); }
std::string Layout::constraint_name(int i) const { return name(cons_, i, ncon_, "constraint"); }

}  // namespace sprintsim::transcription
