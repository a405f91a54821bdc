#pragma once
// Reading a parameter file: the schema is assembled from every module's
// declarations plus the chosen problem's own keys.
#include <string>
#include <vector>

#include "core/params.hpp"

namespace kilonova {

ParameterSchema build_schema(const RawParameters& raw);
Parameters load_parameters(const std::string& file, const std::vector<std::string>& overrides);

}  // namespace kilonova
