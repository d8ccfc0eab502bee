// The page's messages: each bad one is refused with a message naming what is wrong, and the
// order rules hold; frames pack and unpack.
#include "felis/serve/protocol.hpp"

#include <gtest/gtest.h>

#include <string>

namespace felis::serve {
namespace {

std::string refusal(const std::string& text) {
  try {
    parse_message(text);
  } catch (const ProtocolError& e) {
    return e.what();
  }
  return "";
}

TEST(Protocol, GoodMessagesParse) {
  const InputEvent move = parse_message(R"({"t":"move","seq":3,"x":10.5,"y":-2})");
  EXPECT_EQ(move.kind, InputKind::kMove);
  EXPECT_EQ(move.seq, 3u);
  EXPECT_EQ(move.x, 10.5);
  EXPECT_EQ(move.y, -2.0);
  const InputEvent button =
      parse_message(R"({"t":"button","seq":4,"x":1,"y":2,"b":1,"d":1,"m":3})");
  EXPECT_EQ(button.button, 1);
  EXPECT_TRUE(button.down);
  EXPECT_EQ(button.mods, kModCtrl | kModShift);
  const InputEvent key = parse_message(R"({"t":"key","seq":5,"k":90,"d":0,"m":1})");
  EXPECT_EQ(key.key, 90);
  EXPECT_FALSE(key.down);
  EXPECT_EQ(parse_message(R"({"t":"text","seq":6,"s":"1.5é"})").text, "1.5é");
  const InputEvent hello = parse_message(R"({"t":"hello","seq":1,"w":1280,"h":800})");
  EXPECT_EQ(hello.width, 1280);
  EXPECT_EQ(hello.height, 800);
  EXPECT_EQ(parse_message(R"({"t":"wheel","seq":7,"dx":0,"dy":-1.5})").dy, -1.5);
}

TEST(Protocol, BadMessagesAreRefusedNamingTheField) {
  EXPECT_EQ(refusal("not json"), "a message that is not JSON");
  EXPECT_EQ(refusal("[1,2]"), "a message that is not a JSON object");
  EXPECT_EQ(refusal(R"({"seq":1})"), "/t: missing or not a string");
  EXPECT_EQ(refusal(R"({"t":"jump","seq":1})"), "/t: unknown message type \"jump\"");
  EXPECT_EQ(refusal(R"({"t":"move","x":1,"y":1})"), "/seq: missing or not a positive integer");
  EXPECT_EQ(refusal(R"({"t":"move","seq":0,"x":1,"y":1})"),
            "/seq: missing or not a positive integer");
  EXPECT_EQ(refusal(R"({"t":"move","seq":-4,"x":1,"y":1})"),
            "/seq: missing or not a positive integer");
  EXPECT_EQ(refusal(R"({"t":"move","seq":5000000000,"x":1,"y":1})"),
            "/seq: missing or not a positive integer");
  EXPECT_EQ(refusal(R"({"t":"move","seq":1,"x":1})"), "/y: missing");
  EXPECT_EQ(refusal(R"({"t":"move","seq":1,"x":"1","y":1})"), "/x: not a number");
  EXPECT_EQ(refusal(R"({"t":"move","seq":1,"x":1e9,"y":1})"),
            "/x: 1000000000.0 is outside -100000.0 … 100000.0");
  EXPECT_EQ(refusal(R"({"t":"move","seq":1,"x":1,"y":1,"z":1})"),
            "/z: not a field of a move message");
  EXPECT_EQ(refusal(R"({"t":"button","seq":1,"x":1,"y":1,"b":3,"d":1,"m":0})"),
            "/b: 3 is outside 0 … 2");
  EXPECT_EQ(refusal(R"({"t":"button","seq":1,"x":1,"y":1,"b":0,"d":1.5,"m":0})"),
            "/d: not an integer");
  EXPECT_EQ(refusal(R"({"t":"key","seq":1,"k":512,"d":1,"m":0})"), "/k: 512 is outside 0 … 511");
  EXPECT_EQ(refusal(R"({"t":"key","seq":1,"k":-1,"d":1,"m":0})"), "/k: -1 is outside 0 … 511");
  EXPECT_EQ(refusal(R"({"t":"key","seq":1,"k":65,"d":1,"m":16})"), "/m: 16 is outside 0 … 15");
  EXPECT_EQ(refusal(R"({"t":"text","seq":1,"s":""})"), "/s: 0 bytes of text (1 … 256)");
  EXPECT_EQ(refusal(R"({"t":"text","seq":1,"s":")" + std::string(257, 'a') + "\"}"),
            "/s: 257 bytes of text (1 … 256)");
  EXPECT_EQ(refusal(R"({"t":"text","seq":1,"s":"a\nb"})"), "/s: a control character");
  EXPECT_EQ(refusal(R"({"t":"hello","seq":1,"w":0,"h":800})"), "/w: 0 is outside 1 … 4096");
  EXPECT_EQ(refusal(R"({"t":"size","seq":1,"w":800,"h":5000})"), "/h: 5000 is outside 1 … 4096");
  EXPECT_EQ(parse_message(R"({"t":"paste","seq":1,"s":"a\tb\nc"})").text, "a\tb\nc");
  EXPECT_EQ(refusal(R"({"t":"paste","seq":1,"s":"a\u0007"})"), "/s: a control character");
  EXPECT_EQ(refusal(R"({"t":"paste","seq":1,"s":")" + std::string(3073, 'a') + "\"}"),
            "/s: 3073 bytes of pasted text (1 … 3072)");
  const std::string big = R"({"t":"text","seq":1,"s":")" + std::string(5000, 'a') + "\"}";
  EXPECT_EQ(refusal(big), "a message of 5027 bytes (at most 4096)");
  EXPECT_EQ(refusal(R"({"t":"move","seq":1,"x":1,"y":)"), "a message that is not JSON");
}

TEST(Protocol, HelloComesFirstAndSequenceNumbersRise) {
  SequenceCheck order;
  EXPECT_THROW(order.check(parse_message(R"({"t":"move","seq":1,"x":1,"y":1})")), ProtocolError);
  SequenceCheck good;
  good.check(parse_message(R"({"t":"hello","seq":1,"w":900,"h":700})"));
  good.check(parse_message(R"({"t":"move","seq":2,"x":1,"y":1})"));
  good.check(parse_message(R"({"t":"move","seq":5,"x":1,"y":1})"));  // gaps are allowed
  EXPECT_EQ(good.last(), 5u);
  try {
    good.check(parse_message(R"({"t":"move","seq":5,"x":1,"y":1})"));
    ADD_FAILURE() << "a repeated sequence number was taken";
  } catch (const ProtocolError& e) {
    EXPECT_STREQ(e.what(), "sequence number 5 after 5 (out of order)");
  }
  EXPECT_THROW(good.check(parse_message(R"({"t":"move","seq":4,"x":1,"y":1})")), ProtocolError);
  EXPECT_THROW(good.check(parse_message(R"({"t":"hello","seq":9,"w":900,"h":700})")),
               ProtocolError);
}

TEST(Protocol, FrameHeadersRoundTrip) {
  FrameHeader h;
  h.frame = 0x01020304;
  h.ack = 0xfffffffe;
  h.width = 1280;
  h.height = 800;
  h.x = 17;
  h.y = 65535;
  h.w = 3;
  h.h = 4;
  const std::string message = frame_message(h, "JPEG");
  ASSERT_EQ(message.size(), kFrameHeaderBytes + 4);
  EXPECT_EQ(message.substr(0, 4), "FFR1");
  EXPECT_EQ(message.substr(kFrameHeaderBytes), "JPEG");
  const FrameHeader back = read_frame_header(message);
  EXPECT_EQ(back.frame, h.frame);
  EXPECT_EQ(back.ack, h.ack);
  EXPECT_EQ(back.width, h.width);
  EXPECT_EQ(back.height, h.height);
  EXPECT_EQ(back.x, h.x);
  EXPECT_EQ(back.y, h.y);
  EXPECT_EQ(back.w, h.w);
  EXPECT_EQ(back.h, h.h);
  EXPECT_THROW(read_frame_header("FFR1short"), ProtocolError);
  EXPECT_THROW(read_frame_header(std::string(30, 'x')), ProtocolError);
}

}  // namespace
}  // namespace felis::serve
