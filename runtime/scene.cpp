// Layer ranges of a volume and the reference labelling of a scene (paper
// §2.1, §2.3): layers are ranges of field values, precedence picks the first
// volume that gives a material.
#include "runtime/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "runtime/errors.h"

namespace strata {
namespace {

void check_thickness(const LayeredVolume& v, const LayerSpec& s, const char* side) {
    if (s.fill) return;
    if (!(s.thickness >= 0))  // also rejects NaN
        throw RuntimeError(ErrorKind::BadInput, "volume '" + v.name + "': an " + side +
                                                    " layer has thickness " + std::to_string(s.thickness) +
                                                    "; thickness must be a non-negative number or fill");
}

}  // namespace

std::vector<LayerRange> LayeredVolume::ranges() const {
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<LayerRange> in, out;
    // Interior layers stack inward from 0; a fill layer takes the rest, so
    // nothing listed after it can be reached.
    double depth = 0;
    for (const LayerSpec& s : interior) {
        check_thickness(*this, s, "interior");
        double lo = s.fill ? -inf : depth - s.thickness;
        if (lo < depth) in.push_back({lo, depth, s.substance, s.accuracy, s.origin});
        depth = lo;
        if (s.fill) break;
    }
    double height = 0;
    for (const LayerSpec& s : exterior) {
        check_thickness(*this, s, "exterior");
        // fill on an exterior layer: the rest of the outside.
        double hi = s.fill ? inf : height + s.thickness;
        if (hi > height) out.push_back({height, hi, s.substance, s.accuracy, s.origin});
        height = hi;
        if (s.fill) break;
    }
    std::vector<LayerRange> result(in.rbegin(), in.rend());  // deepest first: sorted by lo
    result.insert(result.end(), out.begin(), out.end());
    return result;
}

std::vector<LayerRange> LayeredVolume::lattice_ranges(double h) const {
    std::vector<LayerRange> rs = ranges();
    if (wraps_inner && interior.empty() && !rs.empty() && rs.front().lo == 0) rs.front().lo = -kWrapGapCells * h;
    return rs;
}

double LayeredVolume::depth_needed() const {
    double d = 0;
    for (const LayerRange& r : ranges()) {
        if (std::isfinite(r.lo)) d = std::max(d, std::fabs(r.lo));
        if (std::isfinite(r.hi)) d = std::max(d, std::fabs(r.hi));
    }
    return d;
}

double LayeredVolume::exterior_thickness() const {
    double total = 0;
    for (const LayerSpec& s : exterior) {
        if (s.fill) return std::numeric_limits<double>::infinity();
        if (s.thickness > 0) total += s.thickness;
    }
    return total;
}

// A range holds the values in (lo, hi]: the zero set itself belongs to the
// outermost interior layer, so a volume with only interior layers includes
// its surface. A `nothing` substance gives no material.
const Substance* LayeredVolume::substance_for_value(double value) const {
    if (std::isnan(value)) return nullptr;
    const double inf = std::numeric_limits<double>::infinity();
    double depth = 0;
    for (const LayerSpec& s : interior) {
        if (!s.fill && !(s.thickness >= 0)) return nullptr;
        double lo = s.fill ? -inf : depth - s.thickness;
        if (lo < depth && value <= depth && (value > lo || (s.fill && value == -inf))) {
            if (!s.substance.is_procedural() && s.substance.material == kNoMaterial) return nullptr;
            return &s.substance;
        }
        depth = lo;
        if (s.fill) break;
    }
    double height = 0;
    for (const LayerSpec& s : exterior) {
        if (!s.fill && !(s.thickness >= 0)) return nullptr;
        double hi = s.fill ? inf : height + s.thickness;
        if (hi > height && value > height && value <= hi) {
            if (!s.substance.is_procedural() && s.substance.material == kNoMaterial) return nullptr;
            return &s.substance;
        }
        height = hi;
        if (s.fill) break;
    }
    return nullptr;
}

MaterialId Scene::label(const Vec3& p) const {
    for (const LayeredVolume& v : precedence) {
        if (!v.field) continue;
        const Substance* s = v.substance_for_value(v.field->eval(p));
        if (!s) continue;
        MaterialId m = s->at(p);
        if (m != kNoMaterial) return m;
    }
    return kNoMaterial;
}

}  // namespace strata
