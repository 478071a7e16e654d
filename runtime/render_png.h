// A small software renderer for the README picture and quick looks: the
// visible boundary with a z-buffer, Lambert shading of the vertex colours
// (over each tet's material colour, so interfaces stay crisp),
// a background gradient, and an optional cut-away that clips the model with
// a plane and paints the interior materials on the cross-section (with the
// tets' edges drawn there).
#pragma once
#include <string>

#include "runtime/tet_model.h"

namespace strata {

struct RenderOptions {
    int width = 800, height = 600;
    int supersample = 2;  // per axis (anti-aliasing)
    // Camera around the bounding box centre: azimuth about `up`, elevation
    // above the horizontal plane (a 3/4 view by default); distance in
    // bounding-sphere radii, 0 = fit the model in the frame.
    double azimuth_deg = 35, elevation_deg = 25, distance = 0, fov_deg = 35;
    Vec3 up{0, 1, 0};  // the paper's scripts are y-up (stripes by p.y, the ground plane)
    // Cut-away: keep the half-space dot(p - point, normal) <= 0 and show the
    // materials on the plane. The point is the bounding box centre unless
    // cut_at_centre is false; a zero normal means "towards the camera,
    // turned 55 degrees to its right", which shows the section in 3/4 view.
    bool cut_away = false;
    Vec3 cut_normal{0, 0, 0};
    Vec3 cut_point{0, 0, 0};
    bool cut_at_centre = true;
    bool cut_edges = true;        // draw the tets' edges on the cross-section
    Vec3 light_dir{-0.25, 0.45, 0.85};  // towards the light in camera space (x right, y up, z to the viewer)
};

// Renders into an RGB buffer (width * height * 3, rows top to bottom).
std::vector<uint8_t> render_rgb(const TetModel& model, const RenderOptions& options);

// Renders and writes a PNG atomically. Throws RuntimeError (CannotCreate /
// Io) naming the path, BadInput for a bad image size.
void render_png(const TetModel& model, const std::string& path, const RenderOptions& options = {});

// What `-o picture.png` writes: the outside (left) and the cut-away showing
// the interior materials (right), side by side, each options.width wide.
void render_overview_png(const TetModel& model, const std::string& path, const RenderOptions& options = {});

}  // namespace strata
