#include "core/util/byte_codec.h"

#include <bit>
#include <cstring>

#include "absl/strings/str_cat.h"

namespace xrl::util {

static_assert(std::endian::native == std::endian::little, "the codec assumes a little-endian host");

void ByteWriter::U64(uint64_t v) {
  char b[8];
  std::memcpy(b, &v, 8);
  out_.append(b, 8);
}

void ByteWriter::F64(double v) { U64(std::bit_cast<uint64_t>(v)); }

void ByteWriter::F32(float v) {
  const uint32_t bits = std::bit_cast<uint32_t>(v);
  char b[4];
  std::memcpy(b, &bits, 4);
  out_.append(b, 4);
}

void ByteWriter::Bytes(std::string_view bytes) {
  U64(bytes.size());
  out_.append(bytes);
}

void ByteWriter::F32s(std::span<const float> v) {
  U64(v.size());
  // memcpy from an empty span's null data is undefined, even for zero bytes.
  if (!v.empty()) out_.append(reinterpret_cast<const char*>(v.data()), v.size_bytes());
}

void ByteWriter::F64s(std::span<const double> v) {
  U64(v.size());
  // memcpy from an empty span's null data is undefined, even for zero bytes.
  if (!v.empty()) out_.append(reinterpret_cast<const char*>(v.data()), v.size_bytes());
}

void ByteWriter::I64s(std::span<const int64_t> v) {
  U64(v.size());
  // memcpy from an empty span's null data is undefined, even for zero bytes.
  if (!v.empty()) out_.append(reinterpret_cast<const char*>(v.data()), v.size_bytes());
}

const char* ByteReader::Take(size_t n) {
  if (!ok()) return nullptr;
  if (in_.size() - pos_ < n) {
    Fail(absl::StrCat("truncated: needs ", n, " more bytes, ", in_.size() - pos_, " left"));
    return nullptr;
  }
  const char* p = in_.data() + pos_;
  pos_ += n;
  return p;
}

size_t ByteReader::Length(size_t element_size) {
  const uint64_t n = U64();
  if (!ok()) return 0;
  if (n > (in_.size() - pos_) / element_size) {
    Fail(absl::StrCat("an array of ", n, " elements is longer than the ", in_.size() - pos_,
                      " bytes left"));
    return 0;
  }
  return static_cast<size_t>(n);
}

uint8_t ByteReader::U8() {
  const char* p = Take(1);
  return p == nullptr ? 0 : static_cast<uint8_t>(*p);
}

uint64_t ByteReader::U64() {
  const char* p = Take(8);
  uint64_t v = 0;
  if (p != nullptr) std::memcpy(&v, p, 8);
  return v;
}

double ByteReader::F64() { return std::bit_cast<double>(U64()); }

float ByteReader::F32() {
  const char* p = Take(4);
  uint32_t bits = 0;
  if (p != nullptr) std::memcpy(&bits, p, 4);
  return std::bit_cast<float>(bits);
}

std::string ByteReader::Bytes() {
  const size_t n = Length(1);
  const char* p = Take(n);
  return p == nullptr ? std::string() : std::string(p, n);
}

std::vector<float> ByteReader::F32s() {
  const size_t n = Length(sizeof(float));
  std::vector<float> v(n);
  if (const char* p = Take(n * sizeof(float)); p != nullptr && n > 0) {
    std::memcpy(v.data(), p, n * 4);
  }
  return v;
}

std::vector<double> ByteReader::F64s() {
  const size_t n = Length(sizeof(double));
  std::vector<double> v(n);
  if (const char* p = Take(n * sizeof(double)); p != nullptr && n > 0) {
    std::memcpy(v.data(), p, n * 8);
  }
  return v;
}

std::vector<int64_t> ByteReader::I64s() {
  const size_t n = Length(sizeof(int64_t));
  std::vector<int64_t> v(n);
  if (const char* p = Take(n * sizeof(int64_t)); p != nullptr && n > 0) {
    std::memcpy(v.data(), p, n * 8);
  }
  return v;
}

void ByteReader::F32sInto(std::span<float> out) {
  const size_t n = Length(sizeof(float));
  if (!ok()) return;
  if (n != out.size()) {
    Fail(absl::StrCat("an array of ", n, " floats where ", out.size(), " were expected"));
    return;
  }
  if (const char* p = Take(n * sizeof(float)); p != nullptr && n > 0) {
    std::memcpy(out.data(), p, n * 4);
  }
}

void ByteReader::Fail(absl::string_view message) {
  if (!ok()) return;
  error_ = absl::StrCat(what_, ": ", message, " (at byte ", pos_, ")");
}

absl::Status ByteReader::status(bool require_end) const {
  if (!ok()) return absl::DataLossError(error_);
  if (require_end && pos_ != in_.size()) {
    return absl::DataLossError(
        absl::StrCat(what_, ": ", in_.size() - pos_, " bytes left over after the end"));
  }
  return absl::OkStatus();
}

}  // namespace xrl::util
