// Writes preview pictures of synthetic snapshots, one per colouring, for looking at the
// renderer's output by eye: render_preview OUT_DIR
#include <cstdio>
#include <exception>
#include <filesystem>

#include "render/frame.hpp"
#include "render/offscreen.hpp"
#include "tests/snapshot_fixtures.hpp"

int main(int argc, char** argv) {
  using namespace couette;
  if (argc < 2) {
    std::fprintf(stderr, "usage: render_preview OUT_DIR\n");
    return 2;
  }
  try {
    const std::filesystem::path out = argv[1];
    std::filesystem::create_directories(out);
    const int W = 1280, H = 720;
    OffscreenContext ctx(W, H);
    FrameComposer fc(H);
    const Snapshot r25 = fixtures::synthetic_annulus(25, 0.25);
    for (Colouring c :
         {Colouring::Velocity, Colouring::ForceChains, Colouring::Mobilisation, Colouring::Spin}) {
      FrameOptions o;
      o.title = "R25 (synthetic)";
      o.draw.colouring = c;
      fc.draw(r25, o, W, H);
      write_png(out / (std::string("r25_") + to_string(c) + ".png"), ctx.read());
      o.plots = false;
      o.inner_wall_zoom = true;
      fc.draw(r25, o, W, H);
      write_png(out / (std::string("r25_wall_") + to_string(c) + ".png"), ctx.read());
    }
    FrameOptions o;
    o.title = "R25 (synthetic), whole ring";
    o.draw.replicate = true;
    o.plots = false;
    fc.draw(r25, o, W, H);
    write_png(out / "r25_ring.png", ctx.read());
    o.draw.velocity_log = true;
    fc.draw(r25, o, W, H);
    write_png(out / "r25_ring_log.png", ctx.read());
    const Snapshot r200 = fixtures::synthetic_annulus(200, 1.0 / 24);
    std::printf("R25: %zu grains, %zu contacts; R200: %zu grains, %zu contacts\n", r25.x.size(),
                r25.contacts.size(), r200.x.size(), r200.contacts.size());
    o = FrameOptions{};
    o.title = "R200 (synthetic)";
    o.draw.colouring = Colouring::ForceChains;
    fc.draw(r200, o, W, H);
    write_png(out / "r200_forces.png", ctx.read());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render_preview: %s\n", e.what());
    return 1;
  }
  return 0;
}
