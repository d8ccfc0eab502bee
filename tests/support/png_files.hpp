// PNGs built for tests (issue 12: sessions inside PNGs): chunks framed here with zlib's CRC, so a
// test can make what Felis never writes — a PNG without a session, a damaged chunk, a zip bomb —
// without trusting the code under test. Tests that include it link ZLIB::ZLIB.
#pragma once

#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace felis::test {

// One PNG chunk: length, type, data, CRC-32 of type and data.
inline std::string png_chunk(const std::string& type, const std::string& data) {
  std::string out;
  const auto be32 = [&](std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<char>((v >> s) & 0xff));
  };
  be32(static_cast<std::uint32_t>(data.size()));
  const std::string body = type + data;
  out += body;
  be32(static_cast<std::uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()))));
  return out;
}

// text as one zlib stream.
inline std::string zlib_compressed(const std::string& text) {
  uLongf size = compressBound(static_cast<uLong>(text.size()));
  std::string out(size, '\0');
  compress2(reinterpret_cast<Bytef*>(out.data()), &size,
            reinterpret_cast<const Bytef*>(text.data()), static_cast<uLong>(text.size()), 9);
  out.resize(size);
  return out;
}

// A zlib stream of `mebibytes` MiB of spaces, deflated a MiB at a time: a zip bomb (about a
// thousandth of its size) made without holding what it inflates to.
inline std::string zlib_spaces(std::size_t mebibytes) {
  z_stream stream{};
  deflateInit(&stream, 9);
  std::vector<unsigned char> in(std::size_t{1} << 20, ' ');
  std::vector<unsigned char> piece(std::size_t{1} << 16);
  std::string out;
  for (std::size_t i = 0; i < mebibytes; ++i) {
    stream.next_in = in.data();
    stream.avail_in = static_cast<uInt>(in.size());
    const int flush = i + 1 == mebibytes ? Z_FINISH : Z_NO_FLUSH;
    do {
      stream.next_out = piece.data();
      stream.avail_out = static_cast<uInt>(piece.size());
      deflate(&stream, flush);
      out.append(reinterpret_cast<const char*>(piece.data()), piece.size() - stream.avail_out);
    } while (stream.avail_out == 0);
  }
  deflateEnd(&stream);
  return out;
}

// The data of an iTXt chunk: keyword, NUL, compression flag (1: zlib), method 0, no language
// tag, no translated keyword, then `text` (compressed already when compressed is true).
inline std::string itxt_data(const std::string& keyword, const std::string& text,
                             bool compressed = true) {
  return keyword + std::string(1, '\0') + (compressed ? '\1' : '\0') + std::string(3, '\0') + text;
}

// A valid 1×1 RGBA PNG as a plain encoder writes it: signature, IHDR, one IDAT, IEND; `extra`
// chunks go right after IHDR.
inline std::string tiny_png(const std::string& extra = {}) {
  const std::string ihdr("\0\0\0\1\0\0\0\1\x08\x06\0\0\0", 13);
  return std::string("\x89PNG\r\n\x1a\n", 8) + png_chunk("IHDR", ihdr) + extra +
         png_chunk("IDAT", zlib_compressed(std::string("\0\x10\x20\x30\xff", 5))) +
         png_chunk("IEND", "");
}

// tiny_png carrying `session` as Felis writes it (compressed, under "felis-session").
inline std::string png_with_session(const std::string& session) {
  return tiny_png(png_chunk("iTXt", itxt_data("felis-session", zlib_compressed(session))));
}

}  // namespace felis::test
