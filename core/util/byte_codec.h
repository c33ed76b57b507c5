// A little-endian binary encoding of numbers and arrays, for state that must come back bit for bit
// (training checkpoints): doubles and floats travel as their IEEE bits, never as text.
#ifndef XRL_CORE_UTIL_BYTE_CODEC_H_
#define XRL_CORE_UTIL_BYTE_CODEC_H_

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace xrl::util {

// Appends to a byte string. Arrays are written as their length (u64) then their elements.
class ByteWriter {
 public:
  void U8(uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void U64(uint64_t v);
  void I64(int64_t v) { U64(static_cast<uint64_t>(v)); }
  void F64(double v);
  void F32(float v);
  void Bytes(std::string_view bytes);  // length-prefixed
  void F32s(std::span<const float> v);
  void F64s(std::span<const double> v);
  void I64s(std::span<const int64_t> v);

  const std::string& bytes() const { return out_; }
  std::string Take() { return std::move(out_); }

 private:
  std::string out_;
};

// Reads what ByteWriter wrote, in the same order. Errors are sticky: after the first read past
// the end (or an array longer than `max_elements`), every read returns zeros/empty and status()
// is a DataLossError naming `what` and the byte offset. The input must outlive the reader.
class ByteReader {
 public:
  ByteReader(std::string_view in, std::string what) : in_(in), what_(std::move(what)) {}

  uint8_t U8();
  uint64_t U64();
  int64_t I64() { return static_cast<int64_t>(U64()); }
  double F64();
  float F32();
  std::string Bytes();
  std::vector<float> F32s();
  std::vector<double> F64s();
  std::vector<int64_t> I64s();
  // Reads an array of exactly `n` floats; a different stored length is an error.
  void F32sInto(std::span<float> out);

  // OK, or the first error; also an error when `require_end` and bytes are left over.
  absl::Status status(bool require_end = false) const;
  // Marks the input as malformed (a value out of its range) with `message`.
  void Fail(absl::string_view message);
  bool ok() const { return error_.empty(); }

 private:
  // The next `n` bytes, or null (and an error) when fewer are left.
  const char* Take(size_t n);
  // An array length the input can hold (each element `element_size` bytes), or 0 and an error.
  size_t Length(size_t element_size);

  std::string_view in_;
  size_t pos_ = 0;
  std::string what_;
  std::string error_;
};

}  // namespace xrl::util

#endif  // XRL_CORE_UTIL_BYTE_CODEC_H_
