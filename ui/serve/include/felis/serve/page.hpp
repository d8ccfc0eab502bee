// The page `felis serve` sends (ui/serve/page: index.html, app.js, style.css), embedded in the
// binary when it is built (embed.cmake), so the server needs no file and no internet.
#pragma once

#include <string>
#include <vector>

#include "felis/serve/server.hpp"

namespace felis::serve {

struct PageFile {
  std::string name;  // "index.html"
  std::string bytes;
};
const std::vector<PageFile>& page_files();

// The page as the server's assets: "/" is index.html; content types by extension.
std::vector<ServerOptions::Asset> page_assets();

}  // namespace felis::serve
