// Views of repeated scalar proto fields as std::span (valid while the message is unchanged).
#ifndef XRL_CLIENT_PROTO_SPAN_H_
#define XRL_CLIENT_PROTO_SPAN_H_

#include <google/protobuf/repeated_field.h>

#include <span>

namespace xrl::client {

template <typename T>
std::span<const T> AsSpan(const google::protobuf::RepeatedField<T>& field) {
  return {field.data(), static_cast<size_t>(field.size())};
}

}  // namespace xrl::client

#endif  // XRL_CLIENT_PROTO_SPAN_H_
