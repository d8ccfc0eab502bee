// Text chunks inside PNGs (felis/io/png_text.hpp): the text comes back byte for byte, every
// truncation and damaged byte is refused, and a chunk that inflates past the cap is refused
// without being inflated whole.
#include "felis/io/png_text.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "felis/io/error.hpp"
#include "png_files.hpp"

namespace {

using felis::SessionError;
using namespace felis::io;

// Chunks framed by hand (tests/support/png_files.hpp), so the tests do not trust the code they
// test.
using felis::test::tiny_png;
std::string chunk(const std::string& type, const std::string& data) {
  return felis::test::png_chunk(type, data);
}
std::string zlib(const std::string& text) {
  return felis::test::zlib_compressed(text);
}

std::string itxt(const std::string& keyword, const std::string& after_keyword) {
  return chunk("iTXt", keyword + std::string(1, '\0') + after_keyword);
}

constexpr std::size_t kCap = std::size_t{1} << 20;

std::optional<std::string> find(const std::string& png, std::size_t cap = kCap) {
  return find_png_text(png, kSessionPngKeyword, cap, "x.png");
}

std::string message_of(const std::string& png, std::size_t cap = kCap) {
  try {
    find(png, cap);
  } catch (const SessionError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PngText, TheTextComesBackByteForByte) {
  std::string text = "{\"format\": \"felis-session\"}\n";
  for (int i = 0; i < 256; ++i) text += static_cast<char>(i);  // every byte value, NUL too
  const std::string png = insert_png_chunk(tiny_png(), png_text_chunk(kSessionPngKeyword, text));
  EXPECT_TRUE(is_png(png));
  ASSERT_EQ(find(png), text);
  // Right after IHDR, and nothing else changed: the original is the PNG without the new chunk.
  const std::string original = tiny_png();
  const std::size_t added = png.size() - original.size();
  EXPECT_EQ(png.substr(0, 33) + png.substr(33 + added), original);
  EXPECT_EQ(png.substr(37, 4), "iTXt");
  // An empty text is a text.
  EXPECT_EQ(find(insert_png_chunk(original, png_text_chunk(kSessionPngKeyword, ""))), "");
}

TEST(PngText, APngWithoutTheChunkHasNoText) {
  EXPECT_EQ(find(tiny_png()), std::nullopt);
  // Another keyword, or the keyword as a prefix of a longer one, is not the chunk.
  const std::string other = insert_png_chunk(tiny_png(), png_text_chunk("felis-session-old", "{}"));
  EXPECT_EQ(find(other), std::nullopt);
  EXPECT_EQ(find(insert_png_chunk(tiny_png(), png_text_chunk("Comment", "{}"))), std::nullopt);
}

TEST(PngText, AnUncompressedChunkIsReadToo) {
  const std::string png =
      insert_png_chunk(tiny_png(), itxt("felis-session", std::string("\0\0en\0\0{}", 8)));
  EXPECT_EQ(find(png), "{}");
}

TEST(PngText, EveryTruncationIsRefused) {
  const std::string png =
      insert_png_chunk(tiny_png(), png_text_chunk(kSessionPngKeyword, "{\"a\": 1}"));
  for (std::size_t size = 0; size < png.size(); ++size) {
    const std::string cut = png.substr(0, size);
    const std::string message = message_of(cut);
    EXPECT_NE(message.find(size < 8 ? "not a PNG" : "truncated"), std::string::npos)
        << size << " bytes: " << message;
  }
  EXPECT_EQ(message_of(png.substr(0, png.size() - 12)),
            "x.png: cannot read: the PNG is truncated (it ends at byte " +
                std::to_string(png.size() - 12) + ", before its IEND chunk)");
}

TEST(PngText, EveryDamagedByteIsRefused) {
  const std::string png =
      insert_png_chunk(tiny_png(), png_text_chunk(kSessionPngKeyword, "{\"a\": 1}"));
  for (std::size_t at = 8; at < png.size(); ++at) {
    std::string damaged = png;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x04);
    EXPECT_THROW(find(damaged), SessionError) << "byte " << at;
  }
  std::string crc = png;
  crc[42] ^= 1;  // in the iTXt chunk's keyword
  EXPECT_EQ(message_of(crc),
            "x.png: cannot read: the PNG is damaged (its iTXt chunk at byte 33 fails its CRC "
            "check)");
}

TEST(PngText, AChunkThatInflatesPastTheCapIsRefused) {
  const std::string at_cap(kCap, ' ');
  EXPECT_EQ(find(insert_png_chunk(tiny_png(), png_text_chunk(kSessionPngKeyword, at_cap))), at_cap);
  const std::string bomb =
      insert_png_chunk(tiny_png(), png_text_chunk(kSessionPngKeyword, at_cap + " "));
  EXPECT_LT(bomb.size(), 2000u);  // a thousand times smaller than what it inflates to
  EXPECT_EQ(message_of(bomb),
            "x.png: cannot read: the PNG's \"felis-session\" chunk holds more than 1 MiB, the most "
            "a session may hold");
  // Uncompressed, the same cap.
  const std::string plain = insert_png_chunk(
      tiny_png(), itxt("felis-session", std::string("\0\0\0\0", 4) + at_cap + " "));
  EXPECT_NE(message_of(plain).find("holds more than 1 MiB"), std::string::npos);
}

TEST(PngText, DamagedOrAmbiguousChunksAreRefused) {
  const std::string one = png_text_chunk(kSessionPngKeyword, "{}");
  EXPECT_EQ(message_of(insert_png_chunk(insert_png_chunk(tiny_png(), one), one)),
            "x.png: cannot read: the PNG holds 2 \"felis-session\" chunks: which one is its "
            "session is not clear");
  EXPECT_EQ(message_of(insert_png_chunk(tiny_png(), itxt("felis-session", std::string("\1\0", 2)))),
            "x.png: cannot read: the PNG's \"felis-session\" chunk is damaged (its header is "
            "incomplete)");
  EXPECT_EQ(message_of(insert_png_chunk(
                tiny_png(), itxt("felis-session", std::string("\1\0\0\0", 4) + "not zlib at all"))),
            "x.png: cannot read: the PNG's \"felis-session\" chunk is damaged (its compressed "
            "text: incorrect header check)");
  const std::string deflated = zlib(std::string(5000, 'x'));
  EXPECT_NE(
      message_of(insert_png_chunk(tiny_png(), itxt("felis-session", std::string("\1\0\0\0", 4) +
                                                                        deflated.substr(0, 8))))
          .find("ends early"),
      std::string::npos);
  EXPECT_EQ(message_of(insert_png_chunk(
                tiny_png(), itxt("felis-session", std::string("\1\7\0\0", 4) + deflated))),
            "x.png: cannot read: the PNG's \"felis-session\" chunk is damaged (unknown "
            "compression)");
  EXPECT_EQ(message_of(std::string(kPngSignature) + chunk("IDAT", "") + chunk("IEND", "")),
            "x.png: cannot read: the PNG is damaged (it does not start with an IHDR chunk)");
}

TEST(PngText, APngFileIsToldByItsContent) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "felis_png_text_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "picture.json", std::ios::binary) << tiny_png();
  std::ofstream(dir / "session.png", std::ios::binary) << "{\"format\": \"felis-session\"}";
  EXPECT_TRUE(is_png_file(dir / "picture.json"));
  EXPECT_FALSE(is_png_file(dir / "session.png"));
  EXPECT_FALSE(is_png_file(dir / "missing.png"));
  EXPECT_FALSE(is_png_file(dir));
  // A FIFO is not opened for its content (it would wait for a writer).
  ASSERT_EQ(::mkfifo((dir / "fifo.png").c_str(), 0644), 0);
  EXPECT_FALSE(is_png_file(dir / "fifo.png"));
  // Nor is a link followed.
  std::filesystem::create_symlink("picture.json", dir / "link.png");
  EXPECT_FALSE(is_png_file(dir / "link.png"));
  std::filesystem::remove_all(dir);
}

TEST(PngText, BadKeywordsAndPngsAreRefusedWhenWriting) {
  EXPECT_THROW(png_text_chunk("", "x"), std::invalid_argument);
  EXPECT_THROW(png_text_chunk(std::string(80, 'k'), "x"), std::invalid_argument);
  EXPECT_THROW(insert_png_chunk("not a png", png_text_chunk("k", "x")), std::invalid_argument);
}

}  // namespace
