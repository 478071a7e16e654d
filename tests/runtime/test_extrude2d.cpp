// 2D_EXTRUDE: image readers (PGM/PPM text and binary, PNG through an
// encoder written here with every row filter), the exact 2D distance
// transform against brute force, and a dark disc extruded into a cylinder
// compared with the analytic cylinder distance.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "runtime/distance_transform_2d.h"
#include "runtime/errors.h"
#include "runtime/extrude2d.h"
#include "runtime/image_io.h"
#include "support/test_support.h"

namespace strata {
namespace {

std::filesystem::path write_bytes(const std::filesystem::path& dir, const std::string& name, const std::string& bytes) {
    auto p = dir / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
}

void put_be32(std::string& s, std::uint32_t v) {
    for (int k = 3; k >= 0; --k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
}

void chunk(std::string& png, const std::string& type, const std::string& body) {
    put_be32(png, static_cast<std::uint32_t>(body.size()));
    std::string tb = type + body;
    png += tb;
    put_be32(png, static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(tb.data()), tb.size())));
}

int paeth(int a, int b, int c) {
    int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
    return (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
}

// An 8-bit PNG of `channels` interleaved samples per pixel (1 grey, 2 grey +
// alpha, 3 RGB, 4 RGBA); row y uses filter y % 5.
std::string encode_png(int w, int h, int channels, const std::vector<unsigned char>& px) {
    const int ctype = channels == 1 ? 0 : channels == 2 ? 4 : channels == 3 ? 2 : 6;
    std::string png = "\x89PNG\r\n\x1a\n";
    std::string ihdr;
    put_be32(ihdr, w);
    put_be32(ihdr, h);
    ihdr += std::string{char(8), char(ctype), char(0), char(0), char(0)};
    chunk(png, "IHDR", ihdr);
    const int stride = w * channels;
    std::string raw;
    for (int y = 0; y < h; ++y) {
        int f = y % 5;
        raw.push_back(static_cast<char>(f));
        for (int x = 0; x < stride; ++x) {
            int cur = px[y * stride + x];
            int a = x >= channels ? px[y * stride + x - channels] : 0;
            int b = y > 0 ? px[(y - 1) * stride + x] : 0;
            int c = (x >= channels && y > 0) ? px[(y - 1) * stride + x - channels] : 0;
            int pred = f == 0 ? 0 : f == 1 ? a : f == 2 ? b : f == 3 ? (a + b) / 2 : paeth(a, b, c);
            raw.push_back(static_cast<char>((cur - pred) & 0xff));
        }
    }
    uLongf len = compressBound(raw.size());
    std::string z(len, '\0');
    compress(reinterpret_cast<Bytef*>(z.data()), &len, reinterpret_cast<const Bytef*>(raw.data()), raw.size());
    z.resize(len);
    // Split the stream over two IDAT chunks, as encoders may.
    chunk(png, "IDAT", z.substr(0, z.size() / 2));
    chunk(png, "IDAT", z.substr(z.size() / 2));
    chunk(png, "IEND", "");
    return png;
}

TEST(ImageIo, ReadsNetpbmTextAndBinary) {
    auto dir = test::temp_dir("image_pnm");
    GrayImage a = read_gray_image(write_bytes(dir, "a.pgm", "P2\n# comment\n3 2\n255\n0 128 255\n255 64 0\n").string());
    ASSERT_EQ(a.width, 3);
    ASSERT_EQ(a.height, 2);
    EXPECT_FLOAT_EQ(a.at(1, 0), 128.f / 255);
    EXPECT_FLOAT_EQ(a.at(1, 1), 64.f / 255);
    std::string p5 = "P5 2 2 255\n";
    p5 += std::string{char(0), char(255), char(10), char(200)};
    GrayImage b = read_gray_image(write_bytes(dir, "b.pgm", p5).string());
    EXPECT_FLOAT_EQ(b.at(0, 1), 10.f / 255);
    std::string p6 = "P6\n1 1\n255\n";
    p6 += std::string{char(255), char(0), char(0)};
    GrayImage c = read_gray_image(write_bytes(dir, "c.ppm", p6).string());
    EXPECT_NEAR(c.at(0, 0), 0.2126, 1e-6);  // Rec. 709 luminance of pure red
    GrayImage d = read_gray_image(write_bytes(dir, "d.ppm", "P3 1 1 100 0 100 0\n").string());
    EXPECT_NEAR(d.at(0, 0), 0.7152, 1e-6);
    std::string p5_16 = "P5 1 1 65535\n";
    p5_16 += std::string{char(0x80), char(0x00)};
    EXPECT_NEAR(read_gray_image(write_bytes(dir, "e.pgm", p5_16).string()).at(0, 0), 32768.0 / 65535, 1e-6);
}

TEST(ImageIo, ReadsPngWithEveryFilterAndColourType) {
    auto dir = test::temp_dir("image_png");
    const int w = 7, h = 11;
    std::mt19937 rng(3);
    for (int channels : {1, 2, 3, 4}) {
        std::vector<unsigned char> px(w * h * channels);
        for (auto& v : px) v = static_cast<unsigned char>(rng() & 0xff);
        auto p = write_bytes(dir, "img" + std::to_string(channels) + ".png", encode_png(w, h, channels, px));
        GrayImage img = read_gray_image(p.string());
        ASSERT_EQ(img.width, w);
        ASSERT_EQ(img.height, h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const unsigned char* q = &px[(y * w + x) * channels];
                double lum = channels <= 2 ? q[0] / 255.0 : (0.2126 * q[0] + 0.7152 * q[1] + 0.0722 * q[2]) / 255.0;
                double alpha = channels == 2 ? q[1] / 255.0 : channels == 4 ? q[3] / 255.0 : 1.0;
                ASSERT_NEAR(img.at(x, y), alpha * lum + (1 - alpha), 1e-5) << channels << " channels at " << x << "," << y;
            }
    }
}

TEST(ImageIo, ErrorsNameTheFile) {
    auto dir = test::temp_dir("image_err");
    try {
        read_gray_image((dir / "missing.ppm").string());
        FAIL();
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::MissingInput);
        EXPECT_EQ(std::string(e.what()), (dir / "missing.ppm").string() + ": no such file");
    }
    auto junk = write_bytes(dir, "junk.png", "GIF89a....");
    try {
        read_gray_image(junk.string());
        FAIL();
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_EQ(std::string(e.what()),
                  junk.string() + ": not a supported image (expected PNG or PGM/PPM: P2, P3, P5, P6)");
    }
    std::string png = encode_png(2, 2, 1, {1, 2, 3, 4});
    png[png.size() - 20] ^= 0x55;  // corrupt the last IDAT
    auto bad = write_bytes(dir, "bad.png", png);
    try {
        read_gray_image(bad.string());
        FAIL();
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_NE(std::string(e.what()).find("corrupt PNG"), std::string::npos) << e.what();
    }
    auto truncated = write_bytes(dir, "short.pgm", std::string("P5 4 4 255\n") + "abc");
    EXPECT_THROW(read_gray_image(truncated.string()), RuntimeError);
}

TEST(DistanceTransform2D, MatchesBruteForce) {
    const int w = 37, h = 23;
    std::mt19937 rng(11);
    std::vector<std::uint8_t> f(w * h, 0);
    for (auto& v : f) v = (rng() % 17) == 0;
    std::vector<double> d = squared_distance_transform(f, w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double best = INFINITY;
            for (int yy = 0; yy < h; ++yy)
                for (int xx = 0; xx < w; ++xx)
                    if (f[yy * w + xx]) best = std::min(best, double((x - xx) * (x - xx) + (y - yy) * (y - yy)));
            ASSERT_EQ(d[y * w + x], best) << x << "," << y;
        }
    std::vector<std::uint8_t> none(w * h, 0);
    EXPECT_TRUE(std::isinf(squared_distance_transform(none, w, h)[5]));
}

TEST(Extrude2D, DarkDiscBecomesACylinder) {
    auto dir = test::temp_dir("extrude_disc");
    const int n = 101;
    const double R = 30.25;  // pixels
    std::string pgm = "P5\n" + std::to_string(n) + " " + std::to_string(n) + "\n255\n";
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) pgm.push_back(std::hypot(x - 50, y - 50) < R ? char(20) : char(235));
    auto path = write_bytes(dir, "disc.pgm", pgm);
    Extrude2DOptions opt;
    opt.size = 2.0;
    opt.axis = 1;
    opt.lo = -0.4;
    opt.hi = 0.6;
    opt.center = {0.1, 0.0, -0.2};
    auto f = make_extrude2d(path.string(), opt);
    const double px = 2.0 / n, radius = R * px;
    EXPECT_DOUBLE_EQ(f->pixel_size(), px);
    // Bounds: the disc's pixel squares over the height range.
    Box b = f->bounds();
    EXPECT_NEAR(b.lo.y, -0.4, 1e-12);
    EXPECT_NEAR(b.hi.y, 0.6, 1e-12);
    EXPECT_NEAR(b.hi.x - 0.1, radius, 1.5 * px);
    EXPECT_NEAR(-0.2 - b.lo.z, radius, 1.5 * px);

    std::mt19937 rng(5);
    // Over the image (which spans +-1 around the centre) the 2D distance is
    // exact up to the pixel grid; beyond it, it is an upper bound.
    std::uniform_real_distribution<double> u(-1.0, 1.0), hgt(-1.0, 1.2), far(1.0, 2.0);
    double worst = 0;
    for (int s = 0; s < 2000; ++s) {
        Vec3 p{0.1 + u(rng), hgt(rng), -0.2 + u(rng)};
        double rad = std::hypot(p.x - 0.1, p.z + 0.2) - radius;
        double ax = std::max(-0.4 - p.y, p.y - 0.6);
        double exact = (rad <= 0 && ax <= 0) ? std::max(rad, ax) : std::hypot(std::max(rad, 0.0), std::max(ax, 0.0));
        double got = f->eval(p);
        worst = std::max(worst, std::fabs(got - exact));
        if (std::fabs(exact) > px) {
            ASSERT_EQ(got < 0, exact < 0) << p.x << " " << p.y << " " << p.z;
        }
        Vec3 q{0.1 + far(rng) * (s % 2 ? 1 : -1), hgt(rng), -0.2 + u(rng)};
        double qrad = std::hypot(q.x - 0.1, q.z + 0.2) - radius;
        double qax = std::max(0.0, std::max(-0.4 - q.y, q.y - 0.6));
        ASSERT_GE(f->eval(q), std::hypot(qrad, qax) - px);
    }
    EXPECT_LE(worst, px);
    RecordProperty("worst_over_pixel", std::to_string(worst / px));
    // Sampling on a grid uses the same values.
    Grid g;
    g.nx = g.ny = g.nz = 9;
    g.h = 0.25;
    g.origin = {-0.9, -0.9, -1.2};
    std::vector<float> v;
    f->sample(g, 1.0, v);
    EXPECT_FLOAT_EQ(v[g.index(4, 4, 4)], static_cast<float>(f->eval(g.point(4, 4, 4))));
}

TEST(Extrude2D, BlankImageAndBadOptionsAreErrors) {
    GrayImage white;
    white.width = white.height = 4;
    white.luminance.assign(16, 1.0f);
    try {
        Extrude2DField f(white, "roots.ppm", {});
        FAIL();
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_NE(std::string(e.what()).find("roots.ppm: no pixel is darker than the threshold"), std::string::npos);
    }
    GrayImage black = white;
    black.luminance.assign(16, 0.0f);
    Extrude2DOptions bad;
    bad.size = -1;
    EXPECT_THROW(Extrude2DField(black, "x", bad), RuntimeError);
    // An all-dark image is a square prism whose walls are the image border.
    Extrude2DOptions opt;
    opt.size = 4;
    opt.axis = 2;
    Extrude2DField sq(black, "black", opt);
    EXPECT_NEAR(sq.eval({0, 0, 0}), -0.5, 1e-9);  // the slab face (|z| <= 0.5) is nearest
    EXPECT_NEAR(sq.eval({3, 0, 0}), 1.0, 0.5);    // one unit beyond the border at x = 2
}

}  // namespace
}  // namespace strata
