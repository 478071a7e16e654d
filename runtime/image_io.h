// Greyscale images for 2D_EXTRUDE: PGM/PPM (P2, P3, P5, P6; 8 or 16 bit)
// and PNG (8/16-bit grey, grey+alpha, RGB, RGBA, 8-bit palette;
// non-interlaced), inflated with zlib. Colour is reduced to luminance;
// transparent pixels are composited over white.
#pragma once
#include <string>
#include <vector>

namespace strata {

struct GrayImage {
    int width = 0, height = 0;
    std::vector<float> luminance;  // row-major, row 0 at the top, values in [0, 1]
    float at(int x, int y) const { return luminance[static_cast<std::size_t>(y) * width + x]; }
};

// Throws RuntimeError: MissingInput (absent/unreadable), BadInput (not a
// supported image, truncated, corrupt), naming the file.
GrayImage read_gray_image(const std::string& path);

}  // namespace strata
