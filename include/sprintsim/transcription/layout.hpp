#pragma once
/// The Layout owns every variable and constraint index of a transcribed
/// problem and can name any of them, e.g. "q[knee_angle_r]@trial0.node12"
/// (STYLE.md principle 4). Blocks are declared once, when the problem is
/// built; evaluation only writes into the slots they define.
#include <string>
#include <vector>

namespace sprintsim::transcription {

class Layout {
public:
  /// A block of `nodes` × elements.size() entries, node-major: index =
  /// offset + node · elements.size() + element. `trial` "" for shared blocks
  /// (one "node": parameters). Returns the block id.
  int add_variables(const std::string& group, std::vector<std::string> elements, const std::string& trial, int nodes);
  int add_constraints(const std::string& group, std::vector<std::string> elements, const std::string& trial, int nodes);

  int num_variables() const { return nvar_; }
  int num_constraints() const { return ncon_; }

  /// Index of one entry; throws naming the unknown group, trial or element.
  int variable(const std::string& group, const std::string& trial, int node, const std::string& element) const;
  int constraint(const std::string& group, const std::string& trial, int node, const std::string& element) const;
  int variable_offset(int block) const { return vars_.at(static_cast<size_t>(block)).offset; }
  int constraint_offset(int block) const { return cons_.at(static_cast<size_t>(block)).offset; }

  std::string variable_name(int index) const;
  std::string constraint_name(int index) const;

private:
  struct Block {
    std::string group, trial;
    std::vector<std::string> elements;
    int nodes = 1, offset = 0;
  };
  static int find(const std::vector<Block>& blocks, const std::string& what, const std::string& group,
                  const std::string& trial, int node, const std::string& element);
  static std::string name(const std::vector<Block>& blocks, int index, int total, const char* what);
  std::vector<Block> vars_, cons_;
  int nvar_ = 0, ncon_ = 0;
};

}  // namespace sprintsim::transcription
