// A small software renderer for the README picture and quick looks: the
// visible boundary with a z-buffer, Lambert shading of the vertex colours,
// a background gradient, and an optional cut-away that clips the model with
// a plane and paints the interior materials on the cross-section.
#pragma once
#include <string>

#include "runtime/tet_model.h"

namespace strata {

struct RenderOptions {
    int width = 800, height = 600;
    // Camera direction in spherical angles around the model's centre
    // (3/4 view by default), distance in bounding-sphere radii.
    double azimuth_deg = 35, elevation_deg = 25, distance = 2.8, fov_deg = 35;
    bool cut_away = false;        // clip with the plane below
    Vec3 cut_normal{0, 0, 1};     // keeps the half-space dot(p - point, normal) <= 0
    Vec3 cut_point{0, 0, 0};      // relative: fractions of the bounding box, 0.5 = centre
    bool cut_at_centre = true;    // cut_point = bounding box centre
    Vec3 light_dir{-0.4, 0.6, 0.7};  // towards the light, camera space
};

// Throws RuntimeError (CannotCreate / Io) naming the path.
void render_png(const TetModel& model, const std::string& path, const RenderOptions& options = {});

}  // namespace strata
