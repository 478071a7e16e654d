// write_model: dispatch on the file extension.
#include "runtime/model_io.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "runtime/errors.h"

namespace strata {

void write_model(const TetModel& model, const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::string lower = ext;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    if (lower == ".vtu") return write_vtu(model, path);
    if (lower == ".msh") return write_gmsh(model, path);
    if (lower == ".mesh") return write_medit(model, path);
    if (lower == ".node") return write_tetgen(model, path);
    if (lower == ".ele") return write_tetgen(model, std::filesystem::path(path).replace_extension(".node").string());
    if (lower == ".obj") return write_surface_obj(model.boundary_surface(), path);
    if (lower == ".ply") return write_surface_ply(model.boundary_surface(), path);
    throw RuntimeError(ErrorKind::BadInput, "unknown output format '" + (ext.empty() ? path : ext) +
                                                "'; use .vtu, .msh, .mesh, .node, .obj or .ply");
}

}  // namespace strata
