// The embedded page as the server's assets.
#include "felis/serve/page.hpp"

namespace felis::serve {

std::vector<ServerOptions::Asset> page_assets() {
  std::vector<ServerOptions::Asset> assets;
  for (const PageFile& file : page_files()) {
    const std::string& name = file.name;
    const auto ext = name.substr(name.rfind('.') + 1);
    const std::string type = ext == "html"  ? "text/html; charset=utf-8"
                             : ext == "js"  ? "text/javascript; charset=utf-8"
                             : ext == "css" ? "text/css; charset=utf-8"
                                            : "application/octet-stream";
    assets.push_back({name == "index.html" ? "/" : "/" + name, type, file.bytes});
  }
  return assets;
}

}  // namespace felis::serve
