#include "curvemesh/io/units.h"

#include "curvemesh/core/error.h"

namespace curvemesh::io {
namespace {

struct NamedUnit {
  const char* name;
  double meters;
};
constexpr NamedUnit kUnits[] = {{"mm", 1e-3}, {"m", 1}, {"in", 0.0254}};

}  // namespace

std::vector<std::string> mesh_unit_names() {
  std::vector<std::string> names{"file"};
  for (const auto& u : kUnits) names.emplace_back(u.name);
  return names;
}

MeshUnit mesh_unit(const std::string& requested, const std::string& file_unit, double file_unit_in_meters) {
  if (requested == "file" || requested == file_unit) return {file_unit, 1};
  for (const auto& u : kUnits)
    if (requested == u.name) return {u.name, file_unit_in_meters / u.meters};
  std::string list;
  for (const auto& name : mesh_unit_names()) list += (list.empty() ? "" : ", ") + name;
  throw Error(Stage::cli, ExitCode::usage, "unknown --units '" + requested + "' (use one of: " + list + ")");
}

}  // namespace curvemesh::io
