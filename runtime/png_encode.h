// Minimal PNG encoder: 8-bit RGB, zlib-compressed IDAT, chunk CRCs computed
// here (ISO 3309 / PNG spec §5.5).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace strata {

// rgb: width * height * 3 bytes, rows top to bottom. Returns the file bytes.
std::string encode_png(const std::vector<uint8_t>& rgb, int width, int height);

// CRC-32 as used by PNG chunks (polynomial 0xEDB88320, reflected).
uint32_t png_crc32(const uint8_t* data, std::size_t n, uint32_t crc = 0);

}  // namespace strata
