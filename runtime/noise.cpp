// Improved Perlin noise: quintic fade 6t^5 - 15t^4 + 10t^3 and the twelve
// cube-edge gradient directions (Perlin 2002), hashed through a permutation
// of 0..255 that a splitmix64 generator shuffles (Fisher-Yates) from the
// seed. splitmix64 and the shuffle are written out here, not taken from
// <random>, so the table is the same on every platform and library.
#include "runtime/noise.h"

#include <cmath>
#include <sstream>
#include <string>

#include "runtime/errors.h"

namespace strata {
namespace {

std::uint64_t splitmix64(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
double lerp(double t, double a, double b) { return a + t * (b - a); }

// Dot product of (x, y, z) with one of the 12 edge directions (4 repeated).
double grad(int hash, double x, double y, double z) {
    int h = hash & 15;
    double u = h < 8 ? x : y;
    double v = h < 4 ? y : (h == 12 || h == 14 ? x : z);
    return ((h & 1) ? -u : u) + ((h & 2) ? -v : v);
}

std::string num(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

class NoiseField : public Field {
public:
    NoiseField(double scale, double amplitude, int octaves, double offset, std::uint64_t seed)
        : noise_(seed), scale_(scale), amplitude_(amplitude), octaves_(octaves), offset_(offset) {}
    double eval(const Vec3& p) const override {
        Vec3 q = p / scale_;
        double n = octaves_ > 0 ? noise_.turbulence(q, octaves_) : noise_(q);
        return offset_ + amplitude_ * n;
    }
    Box bounds() const override { return Box::infinite(); }

private:
    PerlinNoise noise_;
    double scale_, amplitude_;
    int octaves_;  // 0: plain noise
    double offset_;
};

void check(const char* what, double scale, double amplitude, double offset) {
    if (!(scale > 0) || !std::isfinite(scale))
        throw RuntimeError(ErrorKind::BadInput, std::string(what) + ": scale must be a positive number, got " + num(scale));
    if (!std::isfinite(amplitude) || !std::isfinite(offset))
        throw RuntimeError(ErrorKind::BadInput, std::string(what) + ": amplitude and offset must be finite numbers");
}

}  // namespace

PerlinNoise::PerlinNoise(std::uint64_t seed) {
    std::array<std::uint8_t, 256> p;
    for (int i = 0; i < 256; ++i) p[i] = static_cast<std::uint8_t>(i);
    std::uint64_t state = seed;
    for (int i = 255; i > 0; --i) {
        int j = static_cast<int>(splitmix64(state) % static_cast<std::uint64_t>(i + 1));
        std::swap(p[i], p[j]);
    }
    for (int i = 0; i < 512; ++i) perm_[i] = p[i & 255];
}

double PerlinNoise::operator()(const Vec3& in) const {
    double fx = std::floor(in.x), fy = std::floor(in.y), fz = std::floor(in.z);
    // Wrap the cell index into the 256-periodic table (works for negatives).
    int X = static_cast<int>(static_cast<long long>(fx) & 255), Y = static_cast<int>(static_cast<long long>(fy) & 255),
        Z = static_cast<int>(static_cast<long long>(fz) & 255);
    double x = in.x - fx, y = in.y - fy, z = in.z - fz;
    double u = fade(x), v = fade(y), w = fade(z);
    const auto& P = perm_;
    int A = P[X] + Y, AA = P[A] + Z, AB = P[A + 1] + Z;
    int B = P[X + 1] + Y, BA = P[B] + Z, BB = P[B + 1] + Z;
    return lerp(w,
                lerp(v, lerp(u, grad(P[AA], x, y, z), grad(P[BA], x - 1, y, z)),
                     lerp(u, grad(P[AB], x, y - 1, z), grad(P[BB], x - 1, y - 1, z))),
                lerp(v, lerp(u, grad(P[AA + 1], x, y, z - 1), grad(P[BA + 1], x - 1, y, z - 1)),
                     lerp(u, grad(P[AB + 1], x, y - 1, z - 1), grad(P[BB + 1], x - 1, y - 1, z - 1))));
}

double PerlinNoise::turbulence(const Vec3& p, int octaves) const {
    double sum = 0, f = 1;
    for (int i = 0; i < octaves; ++i) {
        sum += std::fabs((*this)(p * f)) / f;
        f *= 2;
    }
    return sum;
}

namespace {
const PerlinNoise& default_noise() {
    static const PerlinNoise n(0);
    return n;
}
}  // namespace

double perlin_noise(Vec3 p) { return default_noise()(p); }
double turbulence(Vec3 p, int octaves) { return default_noise().turbulence(p, octaves); }

FieldPtr make_noise_field(double scale, double amplitude, double offset, std::uint64_t seed) {
    check("noise", scale, amplitude, offset);
    return std::make_shared<NoiseField>(scale, amplitude, 0, offset, seed);
}

FieldPtr make_turbulence_field(double scale, double amplitude, int octaves, double offset, std::uint64_t seed) {
    check("turbulence", scale, amplitude, offset);
    if (octaves < 1 || octaves > 16)
        throw RuntimeError(ErrorKind::BadInput,
                           "turbulence: octaves must be between 1 and 16, got " + std::to_string(octaves));
    return std::make_shared<NoiseField>(scale, amplitude, octaves, offset, seed);
}

}  // namespace strata
