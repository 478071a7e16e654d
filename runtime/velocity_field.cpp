#include "runtime/velocity_field.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>

#include "runtime/errors.h"
#include "runtime/fast_marching.h"
#include "runtime/grid_field.h"
#include "runtime/narrow_band.h"

namespace strata {

void arrival_time(const Grid& grid, const std::vector<float>& phi, const std::vector<float>* speed, double limit,
                  std::vector<float>& out) {
    std::vector<std::uint8_t> known;
    band_from_samples(grid, phi, out, known);
    bool any = false;
    for (std::size_t i = 0; i < out.size(); ++i) {
        if (!known[i]) {
            // No band vertex reachable: the sign of phi is the only information.
            out[i] = phi[i] <= 0 ? -0.0f : 0.0f;
            continue;
        }
        any = true;
        if (speed) out[i] = static_cast<float>(out[i] / (*speed)[i]);
    }
    if (!any) {
        // The zero set misses the lattice: everything is inside or outside.
        float lim = static_cast<float>(std::min(limit, static_cast<double>(std::numeric_limits<float>::max())));
        for (std::size_t i = 0; i < out.size(); ++i) out[i] = phi[i] <= 0 ? -lim : lim;
        return;
    }
    FastMarchingOptions opt;
    opt.limit = limit;
    opt.speed = speed;
    fast_march(grid, out, known, opt);
}

VelocityField::VelocityField(FieldPtr base, FieldPtr speed_field, double constant_speed, VelocityOptions options)
    : base_(std::move(base)), speed_(std::move(speed_field)), constant_(constant_speed), options_(options) {}

double VelocityField::speed_at(const Vec3& p) const {
    double f = speed_ ? speed_->eval(p) : constant_;
    if (!(f >= options_.min_speed)) f = options_.min_speed;  // also catches NaN
    return f;
}

void VelocityField::sample(const Grid& grid, double band, std::vector<float>& out) const {
    if (!speed_) {
        // Constant speed: T = base / F exactly.
        base_->sample(grid, band * constant_, out);
        for (float& v : out) v = static_cast<float>(v / constant_);
        return;
    }
    std::vector<float> phi, speed(grid.size());
    base_->sample(grid, 3 * grid.h, phi);
    std::atomic<bool> clamped{false};
    tbb::parallel_for(0, grid.nz, [&](int k) {
        for (int j = 0; j < grid.ny; ++j)
            for (int i = 0; i < grid.nx; ++i) {
                double f = speed_->eval(grid.point(i, j, k));
                if (!(f >= options_.min_speed)) {
                    f = options_.min_speed;
                    clamped = true;
                }
                speed[grid.index(i, j, k)] = static_cast<float>(f);
            }
    });
    if (clamped) {
        std::ostringstream m;
        m << "a velocity is below " << options_.min_speed << " (or not positive) somewhere on the lattice; it was raised to "
          << options_.min_speed << " there (add an offset to the velocity function to keep it positive)";
        warn(m.str());
    }
    float fmin = *std::min_element(speed.begin(), speed.end());
    double limit = band + 2.0 * grid.h / fmin;
    arrival_time(grid, phi, &speed, limit, out);
}

void VelocityField::build_internal() const {
    std::call_once(internal_once_, [&] {
        Box b = base_->bounds();
        if (!b.finite() || b.empty()) return;
        Vec3 s = b.size();
        double longest = std::max({s.x, s.y, s.z});
        Box grown = b.grown(options_.grow * longest + 1e-9);
        Grid g = Grid::covering(grown, std::max(options_.resolution, 2));
        std::vector<float> values;
        sample(g, std::numeric_limits<double>::infinity(), values);
        internal_ = std::make_shared<GridField>(g, std::move(values), b);
    });
}

double VelocityField::eval(const Vec3& p) const {
    if (!speed_) return base_->eval(p) / constant_;
    build_internal();
    if (internal_) {
        const auto& gf = static_cast<const GridField&>(*internal_);
        if (gf.grid().bounds().contains(p)) return gf.eval(p);
    }
    // Beyond the lattice (or with unbounded base): the base value over the local speed.
    return base_->eval(p) / speed_at(p);
}

double VelocityField::max_speed() const {
    if (!speed_) return constant_;
    std::call_once(max_once_, [&] {
        Box b = base_->bounds();
        if (!b.finite() || b.empty()) {
            max_speed_ = 1.0;
            return;
        }
        Vec3 s = b.size();
        Grid g = Grid::covering(b.grown(options_.grow * std::max({s.x, s.y, s.z}) + 1e-9), 32);
        double m = options_.min_speed;
        for (int k = 0; k < g.nz; ++k)
            for (int j = 0; j < g.ny; ++j)
                for (int i = 0; i < g.nx; ++i) m = std::max(m, speed_at(g.point(i, j, k)));
        max_speed_ = m;
    });
    return max_speed_;
}

bool is_velocity_field(const Field& f) { return dynamic_cast<const VelocityField*>(&f) != nullptr; }

double spatial_reach(const Field& f) {
    if (auto* vf = dynamic_cast<const VelocityField*>(&f)) return vf->max_speed();
    return 1.0;
}

FieldPtr make_velocity_field(FieldPtr base, double speed, VelocityOptions options) {
    if (!base) throw RuntimeError(ErrorKind::Internal, "velocity: null base field");
    if (!(speed > 0) || !std::isfinite(speed)) {
        std::ostringstream m;
        m << "velocity must be a positive number, got " << speed;
        throw RuntimeError(ErrorKind::BadInput, m.str());
    }
    if (speed == 1.0) return base;
    return std::make_shared<VelocityField>(std::move(base), nullptr, speed, options);
}

FieldPtr make_velocity_field(FieldPtr base, FieldPtr speed, VelocityOptions options) {
    if (!base || !speed) throw RuntimeError(ErrorKind::Internal, "velocity: null field");
    return std::make_shared<VelocityField>(std::move(base), std::move(speed), 1.0, options);
}

}  // namespace strata
