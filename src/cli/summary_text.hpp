#pragma once
// Human-readable summaries of a configuration, shared by `build` and `info`.
#include <string>

#include "oedo/analysis/observables.hpp"
#include "oedo/model/model.hpp"
#include "oedo/model/state.hpp"

namespace oedo::cli {

std::string summary_text(const State& state, const Model& model, double pressure);

}  // namespace oedo::cli
