#pragma once
// Helpers the reader tests share: files from bytes, compressed payloads, typed sample values
// in either byte order, and catching the dasray::Error a call must throw.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <span>
#include <sstream>
#include <string>
#include <type_traits>

#include "dasray/error.h"
#include "io/zlib_deflate.h"

namespace dasray::test {

inline void write_file(const std::filesystem::path& path, const std::string& bytes) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// gzip (NRRD) or zlib (MetaImage) stream of `data`.
inline std::string compress(const std::string& data, bool gzip) {
  std::ostringstream out;
  io::Deflater deflater(out, gzip);
  deflater.write(std::as_bytes(std::span(data.data(), data.size())));
  deflater.finish();
  return out.str();
}
inline std::string gzip(const std::string& data) { return compress(data, true); }
inline std::string zlib(const std::string& data) { return compress(data, false); }

// The error fn throws; a test failure (and an empty error) when it throws none.
template <class Fn>
Error error_from(Fn&& fn) {
  try {
    fn();
  } catch (const Error& error) {
    return error;
  }
  ADD_FAILURE() << "expected a dasray::Error";
  return Error(ErrorKind::io, "");
}

// Distinct, type-spanning values so a byte swap or an off-by-one shows.
template <class T>
T sample_value(std::size_t i) {
  if constexpr (std::is_same_v<T, float>) return static_cast<float>(i) * 0.37f - 5.0f;
  if constexpr (std::is_same_v<T, std::int16_t>) return static_cast<std::int16_t>(static_cast<int>((i * 7919) % 65536) - 32768);
  if constexpr (std::is_same_v<T, std::uint16_t>) return static_cast<std::uint16_t>((i * 40503 + 258) % 65536);
  if constexpr (std::is_same_v<T, std::uint8_t>) return static_cast<std::uint8_t>((i * 37 + 1) % 256);
}

template <class T>
std::string big_endian_bytes(T value) {
  std::uint32_t bits = 0;
  if constexpr (std::is_same_v<T, float>) bits = std::bit_cast<std::uint32_t>(value);
  else bits = static_cast<std::uint32_t>(static_cast<std::make_unsigned_t<T>>(value));
  std::string out;
  for (int shift = static_cast<int>(sizeof(T)) * 8 - 8; shift >= 0; shift -= 8)
    out += static_cast<char>((bits >> shift) & 0xff);
  return out;
}

template <class T>
std::string little_endian_bytes(T value) {
  const std::string big = big_endian_bytes(value);
  return std::string(big.rbegin(), big.rend());
}

// 0, 1, 2, ... as uint8: voxel i has value i.
inline std::string counting_bytes(std::size_t count, std::size_t first = 0) {
  std::string out;
  for (std::size_t i = 0; i < count; ++i) out += static_cast<char>((first + i) & 0xff);
  return out;
}

}  // namespace dasray::test
