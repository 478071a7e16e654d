#include "runtime/render_png.h"

#include "runtime/errors.h"

namespace strata {
void render_png(const TetModel&, const std::string& path, const RenderOptions&) {
    throw RuntimeError(ErrorKind::Internal, "cannot write '" + path + "': the PNG renderer is not finished yet");
}
}  // namespace strata
