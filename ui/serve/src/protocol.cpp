// Parsing and checking the page's messages, and packing frames.
#include "felis/serve/protocol.hpp"

#include <cmath>
#include <cstring>
#include <initializer_list>
#include <nlohmann/json.hpp>

namespace felis::serve {

namespace {

using Json = nlohmann::json;

struct Kind {
  const char* name;
  InputKind kind;
  std::initializer_list<const char*> fields;  // besides t and seq
};

const Kind kKinds[] = {
    {"hello", InputKind::kHello, {"w", "h"}},
    {"size", InputKind::kSize, {"w", "h"}},
    {"move", InputKind::kMove, {"x", "y"}},
    {"button", InputKind::kButton, {"x", "y", "b", "d", "m"}},
    {"wheel", InputKind::kWheel, {"dx", "dy"}},
    {"key", InputKind::kKey, {"k", "d", "m"}},
    {"text", InputKind::kText, {"s"}},
    {"leave", InputKind::kLeave, {}},
    {"take", InputKind::kTake, {}},
    {"paste", InputKind::kPaste, {"s"}},
};

[[noreturn]] void fail(const std::string& message) {
  throw ProtocolError(message);
}

double number(const Json& message, const char* field, double low, double high) {
  const Json& value = message.at(field);
  if (!value.is_number()) fail(std::string("/") + field + ": not a number");
  const double x = value.get<double>();
  if (!std::isfinite(x) || x < low || x > high) {
    fail(std::string("/") + field + ": " + value.dump() + " is outside " + Json(low).dump() +
         " … " + Json(high).dump());
  }
  return x;
}

int integer(const Json& message, const char* field, int low, int high) {
  const Json& value = message.at(field);
  if (!value.is_number_integer()) fail(std::string("/") + field + ": not an integer");
  const auto x = value.get<std::int64_t>();
  if (x < low || x > high) {
    fail(std::string("/") + field + ": " + std::to_string(x) + " is outside " +
         std::to_string(low) + " … " + std::to_string(high));
  }
  return static_cast<int>(x);
}

// The string field s: 1 … cap bytes, no control characters (a paste may hold tabs and newlines).
std::string string_field(const Json& message, std::size_t cap, const char* what, bool lines) {
  const Json& s = message.at("s");
  if (!s.is_string()) fail("/s: not a string");
  std::string value = s.get<std::string>();
  if (value.empty() || value.size() > cap) {
    fail("/s: " + std::to_string(value.size()) + " bytes of " + what + " (1 … " +
         std::to_string(cap) + ")");
  }
  for (const char c : value) {
    if (static_cast<unsigned char>(c) < 0x20 && !(lines && (c == '\n' || c == '\t'))) {
      fail("/s: a control character");
    }
  }
  return value;
}

}  // namespace

InputEvent parse_message(std::string_view text) {
  if (text.size() > kMaxMessageBytes) {
    fail("a message of " + std::to_string(text.size()) + " bytes (at most " +
         std::to_string(kMaxMessageBytes) + ")");
  }
  Json message = Json::parse(text, nullptr, false);
  if (message.is_discarded()) fail("a message that is not JSON");
  if (!message.is_object()) fail("a message that is not a JSON object");
  const auto type = message.find("t");
  if (type == message.end() || !type->is_string()) fail("/t: missing or not a string");
  const Kind* kind = nullptr;
  for (const Kind& k : kKinds) {
    if (type->get_ref<const std::string&>() == k.name) kind = &k;
  }
  if (kind == nullptr) fail("/t: unknown message type " + type->dump());
  const auto seq = message.find("seq");
  if (seq == message.end() || !seq->is_number_unsigned() || seq->get<std::uint64_t>() == 0 ||
      seq->get<std::uint64_t>() > 0xffffffffu) {
    fail("/seq: missing or not a positive integer");
  }
  for (auto it = message.begin(); it != message.end(); ++it) {
    if (it.key() == "t" || it.key() == "seq") continue;
    bool known = false;
    for (const char* field : kind->fields) known = known || it.key() == field;
    if (!known) fail("/" + it.key() + ": not a field of a " + kind->name + " message");
  }
  for (const char* field : kind->fields) {
    if (!message.contains(field)) fail(std::string("/") + field + ": missing");
  }

  InputEvent event;
  event.kind = kind->kind;
  event.seq = seq->get<std::uint64_t>();
  switch (event.kind) {
    case InputKind::kHello:
    case InputKind::kSize:
      event.width = integer(message, "w", 1, kMaxFrameSide);
      event.height = integer(message, "h", 1, kMaxFrameSide);
      break;
    case InputKind::kButton:
      event.button = integer(message, "b", 0, 2);
      event.down = integer(message, "d", 0, 1) == 1;
      event.mods = integer(message, "m", 0, 15);
      [[fallthrough]];
    case InputKind::kMove:
      event.x = number(message, "x", -kMaxCoordinate, kMaxCoordinate);
      event.y = number(message, "y", -kMaxCoordinate, kMaxCoordinate);
      break;
    case InputKind::kWheel:
      event.dx = number(message, "dx", -kMaxCoordinate, kMaxCoordinate);
      event.dy = number(message, "dy", -kMaxCoordinate, kMaxCoordinate);
      break;
    case InputKind::kKey:
      event.key = integer(message, "k", 0, kMaxKeyCode);
      event.down = integer(message, "d", 0, 1) == 1;
      event.mods = integer(message, "m", 0, 15);
      break;
    case InputKind::kText:
      event.text = string_field(message, kMaxTextBytes, "text", false);
      break;
    case InputKind::kPaste:
      event.text = string_field(message, kMaxPasteBytes, "pasted text", true);
      break;
    case InputKind::kLeave:
    case InputKind::kTake:
      break;
  }
  return event;
}

void SequenceCheck::check(const InputEvent& event) {
  if (!hello_ && event.kind != InputKind::kHello) fail("a message before hello");
  if (hello_ && event.kind == InputKind::kHello) fail("a second hello");
  if (event.seq <= last_) {
    fail("sequence number " + std::to_string(event.seq) + " after " + std::to_string(last_) +
         " (out of order)");
  }
  hello_ = true;
  last_ = event.seq;
}

namespace {

void put16(std::string& out, std::uint16_t v) {
  out.push_back(static_cast<char>(v & 0xff));
  out.push_back(static_cast<char>(v >> 8));
}
void put32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
std::uint32_t get(std::string_view in, std::size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) {
    v = (v << 8) | static_cast<unsigned char>(in[at + static_cast<std::size_t>(i)]);
  }
  return v;
}

}  // namespace

std::string frame_message(const FrameHeader& header, std::string_view jpeg) {
  std::string out;
  out.reserve(kFrameHeaderBytes + jpeg.size());
  put32(out, kFrameMagic);
  put32(out, header.frame);
  put32(out, header.ack);
  put16(out, header.width);
  put16(out, header.height);
  put16(out, header.x);
  put16(out, header.y);
  put16(out, header.w);
  put16(out, header.h);
  out.append(jpeg);
  return out;
}

FrameHeader read_frame_header(std::string_view message) {
  if (message.size() < kFrameHeaderBytes || get(message, 0, 4) != kFrameMagic) {
    fail("not a frame message");
  }
  FrameHeader h;
  h.frame = get(message, 4, 4);
  h.ack = get(message, 8, 4);
  h.width = static_cast<std::uint16_t>(get(message, 12, 2));
  h.height = static_cast<std::uint16_t>(get(message, 14, 2));
  h.x = static_cast<std::uint16_t>(get(message, 16, 2));
  h.y = static_cast<std::uint16_t>(get(message, 18, 2));
  h.w = static_cast<std::uint16_t>(get(message, 20, 2));
  h.h = static_cast<std::uint16_t>(get(message, 22, 2));
  return h;
}

}  // namespace felis::serve
