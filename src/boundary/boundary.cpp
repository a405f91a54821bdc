#include "boundary/boundary.hpp"

#include "core/params.hpp"

namespace kilonova {

namespace {
const char* const axis_names[3] = {"x", "y", "z"};
}

void declare_boundary_parameters(ParameterSchema& schema) {
  for (const char* axis : axis_names)
    schema.add(string_param("Boundary", axis, "periodic",
                            std::string("boundary on the ") + axis + " faces",
                            {"periodic", "frozen", "open"}));
  schema.add(at_least(real_param("Boundary", "frozen_width", 0.0,
                                 "width of frozen layers; 0 = per particle, 1.1 times its "
                                 "initial kernel reach (support * h)"),
                      0.0));
}

BoundaryConfig read_boundary_config(const Parameters& params) {
  BoundaryConfig config;
  for (int i = 0; i < 3; ++i) {
    const std::string& kind = params.string("Boundary", axis_names[i]);
    config.axis[i] = kind == "periodic" ? BoundaryKind::Periodic
                     : kind == "frozen" ? BoundaryKind::Frozen
                                        : BoundaryKind::Open;
  }
  config.frozen_width = params.real("Boundary", "frozen_width");
  return config;
}

}  // namespace kilonova
