// PNG text chunks (felis/io/png_text.hpp): the chunk framing is PNG's own (length, type, data,
// CRC-32); the CRC and the deflate stream are zlib's.
//
// [SECTION] framing   [SECTION] writing   [SECTION] reading
#include "felis/io/png_text.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "felis/io/error.hpp"

namespace felis::io {

namespace {

// [SECTION] framing
// A chunk's length is at most 2^31 − 1 (PNG 1.2, §3.2).
constexpr std::uint32_t kMaxChunkLength = 0x7fffffffU;

std::uint32_t read_be32(std::string_view bytes, std::size_t at) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at])) << 24 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + 1])) << 16 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + 2])) << 8 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + 3]));
}

void append_be32(std::string& out, std::uint32_t value) {
  for (int shift = 24; shift >= 0; shift -= 8) {
    out.push_back(static_cast<char>((value >> shift) & 0xffU));
  }
}

// CRC-32 of a chunk's type and data, as PNG defines it (zlib's crc32 is that CRC).
std::uint32_t chunk_crc(std::string_view type_and_data) {
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32(crc, reinterpret_cast<const Bytef*>(type_and_data.data()),
              static_cast<uInt>(type_and_data.size()));
  return static_cast<std::uint32_t>(crc);
}

// A chunk's type as a message may quote it: four ASCII letters, or nothing readable.
std::string type_name(std::string_view type) {
  const bool letters = std::all_of(type.begin(), type.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
  });
  return letters ? std::string(type) + " chunk" : std::string("a chunk of unknown type");
}

std::string size_text(std::size_t bytes) {
  return bytes >= (std::size_t{1} << 20) && bytes % (std::size_t{1} << 20) == 0
             ? std::to_string(bytes >> 20) + " MiB"
             : std::to_string(bytes) + " bytes";
}

// Ends a zlib stream on every way out of the reader.
struct InflateStream {
  z_stream stream{};
  bool open = false;
  ~InflateStream() {
    if (open) inflateEnd(&stream);
  }
};

}  // namespace

bool is_png(std::string_view bytes) {
  return bytes.substr(0, kPngSignature.size()) == kPngSignature;
}

bool is_png_file(const std::filesystem::path& path) {
  // O_NONBLOCK: a FIFO at path opens at once (and is then no regular file) instead of waiting.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return false;
  struct stat st {};
  char head[8];
  std::size_t got = 0;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
    while (got < sizeof head) {
      const ssize_t n = ::read(fd, head + got, sizeof head - got);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      got += static_cast<std::size_t>(n);
    }
  }
  ::close(fd);
  return is_png(std::string_view(head, got));
}

// [SECTION] writing
std::string png_text_chunk(std::string_view keyword, std::string_view text) {
  // PNG 1.2 §4.2.3.3: keyword, NUL, compression flag, compression method, language tag, NUL,
  // translated keyword, NUL, text.
  if (keyword.empty() || keyword.size() > 79 || keyword.find('\0') != std::string_view::npos) {
    throw std::invalid_argument("a PNG text keyword has 1 to 79 characters and no NUL");
  }
  if (text.size() > kMaxChunkLength) {
    throw std::invalid_argument("the text is longer than a PNG chunk may be");
  }
  uLongf compressed_size = compressBound(static_cast<uLong>(text.size()));
  std::vector<Bytef> compressed(compressed_size);
  if (compress2(compressed.data(), &compressed_size, reinterpret_cast<const Bytef*>(text.data()),
                static_cast<uLong>(text.size()), Z_DEFAULT_COMPRESSION) != Z_OK) {
    throw std::runtime_error("cannot compress the PNG's text (out of memory)");
  }
  std::string type_and_data = "iTXt";
  type_and_data += keyword;
  type_and_data += std::string_view("\0\1\0\0\0", 5);  // NUL, compressed, zlib, no tag, none
  type_and_data.append(reinterpret_cast<const char*>(compressed.data()), compressed_size);
  const std::size_t length = type_and_data.size() - 4;
  if (length > kMaxChunkLength) {
    throw std::invalid_argument("the text is longer than a PNG chunk may be");
  }
  std::string chunk;
  chunk.reserve(length + 12);
  append_be32(chunk, static_cast<std::uint32_t>(length));
  chunk += type_and_data;
  append_be32(chunk, chunk_crc(type_and_data));
  return chunk;
}

std::string insert_png_chunk(std::string_view png, std::string_view chunk) {
  // The signature, then IHDR: 4 bytes of length (13), "IHDR", 13 bytes of data, 4 of CRC.
  constexpr std::size_t kAfterHeader = 8 + 4 + 4 + 13 + 4;
  if (!is_png(png) || png.size() < kAfterHeader || png.substr(12, 4) != "IHDR" ||
      read_be32(png, 8) != 13) {
    throw std::invalid_argument("not a PNG that starts with its IHDR chunk");
  }
  std::string out;
  out.reserve(png.size() + chunk.size());
  out += png.substr(0, kAfterHeader);
  out += chunk;
  out += png.substr(kAfterHeader);
  return out;
}

// [SECTION] reading
std::optional<std::string> find_png_text(std::string_view png, std::string_view keyword,
                                         std::size_t max_text_bytes, const std::string& source) {
  const auto fail = [&](const std::string& message) -> void {
    throw SessionError(source, "", "cannot read: " + message);
  };
  if (!is_png(png)) fail("not a PNG (it does not start with the PNG signature)");

  // Every chunk up to IEND, checked, before the text is trusted.
  std::vector<std::string_view> found;  // the data of each iTXt chunk under keyword
  std::size_t at = kPngSignature.size();
  for (bool first = true;; first = false) {
    const std::size_t left = png.size() - at;
    if (left == 0) {
      fail("the PNG is truncated (it ends at byte " + std::to_string(at) +
           ", before its IEND chunk)");
    }
    if (left < 12) {
      fail("the PNG is truncated (it ends inside a chunk's header at byte " + std::to_string(at) +
           ")");
    }
    const std::uint32_t length = read_be32(png, at);
    const std::string_view type = png.substr(at + 4, 4);
    if (length > kMaxChunkLength) {
      fail("the PNG is damaged (a chunk at byte " + std::to_string(at) + " claims " +
           std::to_string(length) + " bytes, more than a PNG chunk may hold)");
    }
    if (length > left - 12) {
      fail("the PNG is truncated (it ends inside its " + type_name(type) + " at byte " +
           std::to_string(at) + ")");
    }
    const std::string_view type_and_data = png.substr(at + 4, 4 + std::size_t{length});
    if (chunk_crc(type_and_data) != read_be32(png, at + 8 + length)) {
      fail("the PNG is damaged (its " + type_name(type) + " at byte " + std::to_string(at) +
           " fails its CRC check)");
    }
    if (first && type != "IHDR") fail("the PNG is damaged (it does not start with an IHDR chunk)");
    const std::string_view data = type_and_data.substr(4);
    if (type == "iTXt" && data.size() > keyword.size() &&
        data.substr(0, keyword.size()) == keyword && data[keyword.size()] == '\0') {
      found.push_back(data.substr(keyword.size() + 1));
    }
    if (type == "IEND") break;
    at += 12 + std::size_t{length};
  }
  if (found.empty()) return std::nullopt;
  // Built by appending: `"\"" + std::string(keyword)` makes GCC 12 warn falsely (-Wrestrict).
  std::string chunk_name = "\"";
  chunk_name += keyword;
  chunk_name += "\" chunk";
  if (found.size() > 1) {
    fail("the PNG holds " + std::to_string(found.size()) + " " + chunk_name +
         "s: which one is its session is not clear");
  }

  // After the keyword: compression flag, method, language tag, NUL, translated keyword, NUL.
  std::string_view rest = found.front();
  const std::size_t tag_end = rest.size() >= 2 ? rest.find('\0', 2) : std::string_view::npos;
  const std::size_t translated_end =
      tag_end == std::string_view::npos ? tag_end : rest.find('\0', tag_end + 1);
  if (translated_end == std::string_view::npos) {
    fail("the PNG's " + chunk_name + " is damaged (its header is incomplete)");
  }
  const char flag = rest[0];
  const char method = rest[1];
  const std::string_view text = rest.substr(translated_end + 1);
  const std::string too_large = "the PNG's " + chunk_name + " holds more than " +
                                size_text(max_text_bytes) + ", the most a session may hold";
  if (flag == 0) {
    if (text.size() > max_text_bytes) fail(too_large);
    return std::string(text);
  }
  if (flag != 1 || method != 0) {
    fail("the PNG's " + chunk_name + " is damaged (unknown compression)");
  }

  // Inflated piece by piece: what a chunk claims to hold is never allocated before it is there.
  InflateStream zs;
  if (inflateInit(&zs.stream) != Z_OK) throw std::runtime_error("cannot start zlib's inflate");
  zs.open = true;
  zs.stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  zs.stream.avail_in = static_cast<uInt>(text.size());
  std::string out;
  std::vector<char> piece(std::size_t{1} << 16);
  for (;;) {
    zs.stream.next_out = reinterpret_cast<Bytef*>(piece.data());
    zs.stream.avail_out = static_cast<uInt>(piece.size());
    const int status = inflate(&zs.stream, Z_NO_FLUSH);
    if (status == Z_NEED_DICT || status == Z_DATA_ERROR || status == Z_MEM_ERROR) {
      const std::string why = zs.stream.msg != nullptr ? zs.stream.msg : "invalid data";
      fail("the PNG's " + chunk_name + " is damaged (its compressed text: " + why + ")");
    }
    const std::size_t produced = piece.size() - zs.stream.avail_out;
    if (produced > max_text_bytes - out.size()) fail(too_large);
    out.append(piece.data(), produced);
    if (status == Z_STREAM_END) break;
    if (status == Z_BUF_ERROR) {
      fail("the PNG's " + chunk_name + " is damaged (its compressed text ends early)");
    }
  }
  if (zs.stream.avail_in != 0) {
    fail("the PNG's " + chunk_name + " is damaged (bytes after its compressed text)");
  }
  return out;
}

}  // namespace felis::io
