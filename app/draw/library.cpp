// The draw library's one entry point: its version, for the executable to check, and the Api that
// runs `felis render`, `felis gui`, `felis serve` and writes a study's figure (draw_api.hpp).
#include "draw/commands.hpp"
#include "draw/draw_api.hpp"
#include "felis/ui/snapshot.hpp"

namespace felis::app::draw {

namespace {

class DrawApi final : public Api {
 public:
  void render(const RenderOptions& options, Context& context) const override {
    run_render(options, context);
  }
  void gui(const GuiOptions& options, Context& context) const override {
    run_gui(options, context);
  }
  void serve(const ServeOptions& options, Context& context) const override {
    run_serve(options, context);
  }
  void write_plot_png(const std::filesystem::path& path, const ui::PlotSpec& spec,
                      const io::Inputs& inputs, std::string_view session) const override {
    ui::write_plot_png(path, spec, inputs, session);
  }
};

// Constants: the library holds no state of its own between calls.
const DrawApi kApi{};
const LibraryInfo kInfo{kInterfaceVersion, FELIS_VERSION, layout_fingerprint(), &kApi};

}  // namespace

}  // namespace felis::app::draw

extern "C" __attribute__((visibility("default"))) const felis::app::draw::LibraryInfo*
felis_draw_library() {
  return &felis::app::draw::kInfo;
}
