#pragma once
/// A summary of an imported model for people (text) and programs (JSON).
#include <string>

#include "sprintsim/model/model.hpp"

namespace sprintsim::model {

std::string model_summary_text(const ModelSpec& spec);
/// One JSON object: name, file, document_version, total_mass, gravity,
/// coordinates [{name, default, range, locked, clamped, motion}], bodies
/// [{name, mass, parent, joint}], muscles [names], markers, warnings.
std::string model_summary_json(const ModelSpec& spec);

}  // namespace sprintsim::model
