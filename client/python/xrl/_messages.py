"""Typed messages to plain Python values, and plain values to typed messages."""
from google.protobuf import json_format
from google.protobuf.descriptor import FieldDescriptor

from xrl import errors


def to_dict(message):
    """A message as a dict keyed by proto field names, like `xrlctl -o json` but with Python
    values: every field with its default, enums by name, 64-bit integers as int, bytes as bytes.
    Fields with presence (proto3 `optional`, message fields, oneof members) appear only when set.
    The client's wrappers (xrl.Env, xrl.Explanation, xrl.Job) give their message's dict.
    """
    if hasattr(message, "message") and hasattr(message, "to_dict"):
        return message.to_dict()
    out = {}
    for field in message.DESCRIPTOR.fields:
        if field.label == FieldDescriptor.LABEL_REPEATED:
            out[field.name] = [_value(field, v) for v in getattr(message, field.name)]
        elif field.has_presence and not message.HasField(field.name):
            continue
        else:
            out[field.name] = _value(field, getattr(message, field.name))
    return out


def _value(field, value):
    if field.type == FieldDescriptor.TYPE_MESSAGE:
        return to_dict(value)
    if field.type == FieldDescriptor.TYPE_ENUM:
        enum_value = field.enum_type.values_by_number.get(value)
        return enum_value.name if enum_value is not None else value
    return value


def from_value(value, message_type, what):
    """`value` as a `message_type`: a message of that type (copied), a dict in protobuf's JSON
    mapping (proto or lowerCamel field names), or None (an empty message). An unknown key or a
    mistyped value raises xrl.InvalidArgument naming `what` and the key."""
    message = message_type()
    if value is None:
        return message
    if isinstance(value, message_type):
        message.CopyFrom(value)
        return message
    if isinstance(value, dict):
        try:
            json_format.ParseDict(value, message)
        except json_format.ParseError as e:
            raise errors.InvalidArgument(f"{what}: {e}") from None
        return message
    raise errors.InvalidArgument(
        f"{what}: expected a dict or {message_type.DESCRIPTOR.full_name}, got "
        f"{type(value).__name__}")
