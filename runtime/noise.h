// Perlin gradient noise (Perlin 2002, "Improving Noise") and turbulence
// (Perlin 1985: a sum of |noise| over octaves), with the permutation table
// drawn from a seeded deterministic generator so scripts can vary it.
#pragma once
#include <array>
#include <cstdint>

#include "runtime/field.h"

namespace strata {

class PerlinNoise {
public:
    explicit PerlinNoise(std::uint64_t seed = 0);
    // Smooth noise in about [-1, 1]; 0 at every integer lattice point.
    double operator()(const Vec3& p) const;
    // sum_{i < octaves} |noise(2^i p)| / 2^i
    double turbulence(const Vec3& p, int octaves) const;

private:
    std::array<std::uint8_t, 512> perm_;
};

// Seed-0 noise and turbulence, for the script API.
double perlin_noise(Vec3 p);
double turbulence(Vec3 p, int octaves);

// offset + amplitude * noise(p / scale), as a field (bounds: all of space).
FieldPtr make_noise_field(double scale, double amplitude, double offset, std::uint64_t seed);
// offset + amplitude * turbulence(p / scale, octaves).
FieldPtr make_turbulence_field(double scale, double amplitude, int octaves, double offset, std::uint64_t seed);

}  // namespace strata
