#include "runtime/image_io.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "runtime/errors.h"

namespace strata {
namespace {

[[noreturn]] void bad(const std::string& path, const std::string& what) {
    throw RuntimeError(ErrorKind::BadInput, path + ": " + what);
}

float luminance(double r, double g, double b) { return static_cast<float>(0.2126 * r + 0.7152 * g + 0.0722 * b); }

// --- Netpbm ------------------------------------------------------------------

struct PnmReader {
    const std::string& path;
    const std::string& data;
    std::size_t pos = 2;
    void skip_space() {
        while (pos < data.size()) {
            if (data[pos] == '#') {
                while (pos < data.size() && data[pos] != '\n') ++pos;
            } else if (std::isspace(static_cast<unsigned char>(data[pos]))) {
                ++pos;
            } else {
                break;
            }
        }
    }
    long number() {
        skip_space();
        if (pos >= data.size() || !std::isdigit(static_cast<unsigned char>(data[pos])))
            bad(path, "malformed PNM header or pixel data (expected a number at byte " + std::to_string(pos) + ")");
        long v = 0;
        while (pos < data.size() && std::isdigit(static_cast<unsigned char>(data[pos]))) {
            v = v * 10 + (data[pos++] - '0');
            if (v > 1000000000L) bad(path, "number too large in PNM file");
        }
        return v;
    }
};

GrayImage read_pnm(const std::string& path, const std::string& data) {
    const char kind = data[1];
    const bool color = kind == '3' || kind == '6';
    const bool binary = kind == '5' || kind == '6';
    PnmReader r{path, data};
    GrayImage img;
    long w = r.number(), h = r.number(), maxval = r.number();
    if (w <= 0 || h <= 0) bad(path, "image has no pixels");
    if (w * h > (1L << 28)) bad(path, "image too large");
    if (maxval <= 0 || maxval > 65535) bad(path, "PNM maxval " + std::to_string(maxval) + " out of range 1..65535");
    img.width = static_cast<int>(w);
    img.height = static_cast<int>(h);
    img.luminance.resize(static_cast<std::size_t>(w) * h);
    const int channels = color ? 3 : 1;
    const int bytes = maxval > 255 ? 2 : 1;
    if (binary) {
        ++r.pos;  // exactly one whitespace byte after maxval
        std::size_t need = static_cast<std::size_t>(w) * h * channels * bytes;
        if (data.size() < r.pos + need) bad(path, "truncated pixel data");
    }
    auto sample = [&]() -> double {
        long v;
        if (binary) {
            v = static_cast<unsigned char>(data[r.pos++]);
            if (bytes == 2) v = (v << 8) | static_cast<unsigned char>(data[r.pos++]);
        } else {
            v = r.number();
        }
        if (v > maxval) bad(path, "pixel value above maxval");
        return static_cast<double>(v) / maxval;
    };
    for (auto& px : img.luminance) {
        if (color) {
            double cr = sample(), cg = sample(), cb = sample();
            px = luminance(cr, cg, cb);
        } else {
            px = static_cast<float>(sample());
        }
    }
    return img;
}

// --- PNG ---------------------------------------------------------------------

std::uint32_t be32(const std::string& d, std::size_t p) {
    return (std::uint32_t(static_cast<unsigned char>(d[p])) << 24) |
           (std::uint32_t(static_cast<unsigned char>(d[p + 1])) << 16) |
           (std::uint32_t(static_cast<unsigned char>(d[p + 2])) << 8) | std::uint32_t(static_cast<unsigned char>(d[p + 3]));
}

int paeth(int a, int b, int c) {
    int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
    return (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
}

GrayImage read_png(const std::string& path, const std::string& d) {
    std::size_t pos = 8;
    std::uint32_t w = 0, h = 0;
    int depth = 0, ctype = -1, interlace = 0;
    std::string idat, palette;
    bool seen_header = false, seen_end = false;
    while (pos + 12 <= d.size()) {
        std::uint32_t len = be32(d, pos);
        std::string type = d.substr(pos + 4, 4);
        if (len > d.size() || pos + 12 + len > d.size()) bad(path, "truncated PNG chunk '" + type + "'");
        uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(d.data() + pos + 4), len + 4);
        if (crc != be32(d, pos + 8 + len)) bad(path, "corrupt PNG (CRC mismatch in chunk '" + type + "')");
        const std::size_t body = pos + 8;
        if (type == "IHDR") {
            if (len < 13) bad(path, "corrupt PNG header");
            w = be32(d, body);
            h = be32(d, body + 4);
            depth = static_cast<unsigned char>(d[body + 8]);
            ctype = static_cast<unsigned char>(d[body + 9]);
            interlace = static_cast<unsigned char>(d[body + 12]);
            seen_header = true;
        } else if (type == "PLTE") {
            palette = d.substr(body, len);
        } else if (type == "IDAT") {
            idat.append(d, body, len);
        } else if (type == "IEND") {
            seen_end = true;
            break;
        }
        pos += 12 + len;
    }
    if (!seen_header) bad(path, "PNG without a header chunk");
    if (!seen_end) bad(path, "truncated PNG (no IEND chunk)");
    if (w == 0 || h == 0) bad(path, "image has no pixels");
    if (static_cast<std::uint64_t>(w) * h > (1ULL << 28)) bad(path, "image too large");
    if (interlace) bad(path, "interlaced PNG is not supported (save it non-interlaced)");
    int channels;
    switch (ctype) {
        case 0: channels = 1; break;
        case 2: channels = 3; break;
        case 3: channels = 1; break;
        case 4: channels = 2; break;
        case 6: channels = 4; break;
        default: bad(path, "unknown PNG colour type " + std::to_string(ctype));
    }
    if (!(depth == 8 || (depth == 16 && ctype != 3)))
        bad(path, "PNG bit depth " + std::to_string(depth) + " is not supported (use 8 or 16 bits per channel)");
    if (ctype == 3 && palette.empty()) bad(path, "palette PNG without a palette");

    const std::size_t bpp = static_cast<std::size_t>(channels) * (depth / 8);
    const std::size_t stride = bpp * w;
    std::string raw((stride + 1) * h, '\0');
    uLongf raw_len = static_cast<uLongf>(raw.size());
    int z = uncompress(reinterpret_cast<Bytef*>(raw.data()), &raw_len, reinterpret_cast<const Bytef*>(idat.data()),
                       static_cast<uLong>(idat.size()));
    if (z != Z_OK || raw_len != raw.size()) bad(path, "corrupt PNG image data (inflate failed)");

    // Undo the per-row filters (PNG spec §9).
    std::vector<unsigned char> cur(stride), prev(stride, 0);
    GrayImage img;
    img.width = static_cast<int>(w);
    img.height = static_cast<int>(h);
    img.luminance.resize(static_cast<std::size_t>(w) * h);
    const double maxv = depth == 16 ? 65535.0 : 255.0;
    for (std::uint32_t y = 0; y < h; ++y) {
        const unsigned char* line = reinterpret_cast<const unsigned char*>(raw.data()) + y * (stride + 1);
        const int filter = line[0];
        for (std::size_t x = 0; x < stride; ++x) {
            int a = x >= bpp ? cur[x - bpp] : 0, b = prev[x], c = x >= bpp ? prev[x - bpp] : 0;
            int v = line[1 + x];
            switch (filter) {
                case 0: break;
                case 1: v += a; break;
                case 2: v += b; break;
                case 3: v += (a + b) / 2; break;
                case 4: v += paeth(a, b, c); break;
                default: bad(path, "corrupt PNG (row filter " + std::to_string(filter) + ")");
            }
            cur[x] = static_cast<unsigned char>(v & 0xff);
        }
        for (std::uint32_t x = 0; x < w; ++x) {
            auto ch = [&](int k) {
                std::size_t o = x * bpp + k * (depth / 8);
                double v = depth == 16 ? (cur[o] << 8 | cur[o + 1]) : cur[o];
                return v / maxv;
            };
            double lum, alpha = 1;
            if (ctype == 0) {
                lum = ch(0);
            } else if (ctype == 4) {
                lum = ch(0);
                alpha = ch(1);
            } else if (ctype == 2 || ctype == 6) {
                lum = luminance(ch(0), ch(1), ch(2));
                if (ctype == 6) alpha = ch(3);
            } else {
                std::size_t i = cur[x];
                if (3 * i + 2 >= palette.size()) bad(path, "palette index out of range");
                lum = luminance(static_cast<unsigned char>(palette[3 * i]) / 255.0,
                                static_cast<unsigned char>(palette[3 * i + 1]) / 255.0,
                                static_cast<unsigned char>(palette[3 * i + 2]) / 255.0);
            }
            img.luminance[static_cast<std::size_t>(y) * w + x] = static_cast<float>(alpha * lum + (1 - alpha));
        }
        std::swap(cur, prev);
    }
    return img;
}

}  // namespace

GrayImage read_gray_image(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw RuntimeError(ErrorKind::MissingInput, path + ": no such file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw RuntimeError(ErrorKind::MissingInput, path + ": cannot open the file for reading");
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (data.size() >= 8 && data.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0) return read_png(path, data);
    if (data.size() >= 2 && data[0] == 'P' && (data[1] == '2' || data[1] == '3' || data[1] == '5' || data[1] == '6'))
        return read_pnm(path, data);
    bad(path, "not a supported image (expected PNG or PGM/PPM: P2, P3, P5, P6)");
}

}  // namespace strata
