#include "runtime/procedural_substances.h"

#include <cmath>
#include <memory>
#include <sstream>

#include "runtime/errors.h"
#include "runtime/noise.h"

namespace strata {

Substance make_stripes(Vec3 axis, double period, double offset, std::vector<MaterialId> materials) {
    if (materials.empty()) throw RuntimeError(ErrorKind::BadInput, "stripes: needs at least one material");
    double l = length(axis);
    if (!(l > 0) || !std::isfinite(l)) throw RuntimeError(ErrorKind::BadInput, "stripes: axis must be a non-zero vector");
    if (!(period > 0) || !std::isfinite(period)) {
        std::ostringstream m;
        m << "stripes: period must be a positive number, got " << period;
        throw RuntimeError(ErrorKind::BadInput, m.str());
    }
    if (!std::isfinite(offset)) throw RuntimeError(ErrorKind::BadInput, "stripes: offset must be finite");
    Vec3 a = axis / l;
    const long long count = static_cast<long long>(materials.size());
    Substance s;
    s.procedural_name = "stripes";
    s.procedural = [a, period, offset, count, materials = std::move(materials)](const Vec3& p) {
        double u = std::floor((dot(p, a) - offset) / period);
        if (!std::isfinite(u)) return materials[0];
        long long k = static_cast<long long>(std::fmod(u, static_cast<double>(count)));
        if (k < 0) k += count;
        return materials[static_cast<std::size_t>(k)];
    };
    return s;
}

Substance make_noise_threshold(std::vector<MaterialId> materials, double threshold, double scale, std::uint64_t seed) {
    if (materials.size() != 2) {
        std::ostringstream m;
        m << "noise_threshold: needs exactly 2 materials, got " << materials.size();
        throw RuntimeError(ErrorKind::BadInput, m.str());
    }
    if (!(scale > 0) || !std::isfinite(scale)) {
        std::ostringstream m;
        m << "noise_threshold: scale must be a positive number, got " << scale;
        throw RuntimeError(ErrorKind::BadInput, m.str());
    }
    auto noise = std::make_shared<const PerlinNoise>(seed);
    Substance s;
    s.procedural_name = "noise_threshold";
    MaterialId below = materials[0], above = materials[1];
    s.procedural = [noise, threshold, scale, below, above](const Vec3& p) {
        return (*noise)(p / scale) < threshold ? below : above;
    };
    return s;
}

}  // namespace strata
