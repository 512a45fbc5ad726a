#pragma once
// Draws a couette::Snapshot with GL 3.3 core on whatever context is current (GLFW window or
// OSMesa). Never steps physics; everything it shows comes from the snapshot.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "render/colormap.hpp"
#include "sim/snapshot.hpp"

namespace couette {

enum class Colouring { Velocity, ForceChains, Mobilisation, Spin, LocalOrder, Layer };
const char* to_string(Colouring);
// Accepts "velocity", "forces"/"contacts", "mobilisation"/"friction", "spin", "order"/"psi6",
// "layer"; throws otherwise.
Colouring colouring_from_string(const std::string&);
// The colourings' names, "velocity, forces, ...", for help texts and messages.
std::string colouring_list();

struct DrawOptions {
  Colouring colouring = Colouring::Velocity;
  // Velocity colouring: v_theta/V_theta (annular scenes) or |v|/V_theta when false.
  bool velocity_theta = true;
  // Log colour scale over `log_decades` decades: shows the exponential tail of the profile
  // that a linear scale leaves in one colour.
  bool velocity_log = false;
  float log_decades = 3.0f;
  // Spin colour range +-spin_range; <= 0: the 98th percentile of |spin| of this snapshot.
  float spin_range = 0.0f;
  // Force chains: normal forces are shown relative to this; <= 0: the mean normal force.
  float force_scale = 0.0f;
  // Draw rotated copies of the simulated sector around the whole ring.
  bool replicate = false;
  bool sector_edges = true; // thin lines at theta = 0 and Theta where the periodic seam is
  Rgb background{0.965f, 0.965f, 0.955f};
};

// What a legend must show for the colouring just drawn (the renderer knows the ranges).
struct Legend {
  ColorMap map = ColorMap::Viridis;
  std::string title, title_unicode; // the second with Greek letters, for fonts that have them
  float lo = 0, hi = 1;
  bool log = false; // ticks at powers of ten between 10^lo and 10^hi
  // The map parameter at lo and at hi (force chains run from light to dark, not 0 to 1).
  float t_lo = 0, t_hi = 1;
  bool sliding_swatch = false; // mobilisation: the highlight colour of sliding contacts
  bool wall_swatch = true;     // wall grains are black in every colouring
};
inline constexpr Rgb sliding_colour{0.93f, 0.11f, 0.14f};
// The layer colouring: layers 1 .. kLayerColours in equal steps of viridis (also the trails').
inline constexpr int kLayerColours = 8;
inline Rgb layer_colour(int layer) {
  return sample(ColorMap::Viridis,
                float(std::clamp(layer, 1, kLayerColours) - 1) / float(kLayerColours - 1));
}

// Maps world coordinates to a rectangle of the framebuffer. Pixel coordinates are GL's:
// origin at the lower left of the framebuffer.
struct View {
  double cx = 0, cy = 0;       // world point at the centre of the viewport
  double pixels_per_unit = 10; // zoom
  double rotation = 0;         // radians, applied to world before scaling (sector upright)
  int x = 0, y = 0, width = 1, height = 1; // viewport in the framebuffer

  // Moves the picture by a pixel offset (mouse drag; screen y grows downwards).
  void pan_pixels(double dx, double dy_down);
  // Zooms by `factor` keeping the world point under pixel (px, py_down) fixed.
  void zoom_about(double factor, double px, double py_down);
  // World point drawn at viewport pixel (px, py_down), origin at the viewport's top left.
  void world_at(double px, double py_down, double& wx, double& wy) const;
  // The inverse: viewport pixel (origin top left) where world point (wx, wy) is drawn.
  void pixel_of(double wx, double wy, double& px, double& py_down) const;
};

// The whole cell (or the box of a non-annular scene) in the viewport, the sector upright.
View fit_view(const Snapshot&, int x, int y, int width, int height, bool replicate);
// The first `layers` grain diameters at the inner wall, in the middle of the sector.
View inner_wall_view(const Snapshot&, int x, int y, int width, int height, double layers = 8);

class Renderer {
public:
  // Needs a current GL 3.3 core context whose functions glad has loaded (see gl_loader.hpp).
  // Throws std::runtime_error if a shader does not compile.
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Clears the viewport to the background and draws grains and contacts.
  void draw(const Snapshot&, const View&, const DrawOptions&);
  // The legend of the last draw.
  const Legend& legend() const { return legend_; }

  // Per-grain colours (RGBA packed as in colormap.hpp) for a snapshot: exposed for tests.
  static std::vector<std::uint32_t> grain_colours(const Snapshot&, const DrawOptions&, Legend*);

private:
  // What the uploaded buffers were made from (fill_buffers).
  struct BufferKey {
    const void* x = nullptr;
    std::uint64_t step = 0;
    double time = 0;
    std::size_t grains = 0, contacts = 0;
    double V_theta = 0;
    Colouring colouring{};
    bool velocity_theta = false, velocity_log = false;
    float log_decades = 0, spin_range = 0, force_scale = 0;
    bool sector_edges = false;
    bool operator==(const BufferKey&) const = default;
  };
  void fill_buffers(const Snapshot&, const DrawOptions&);
  struct Gl;
  Gl* gl_;
  Legend legend_;
  std::vector<float> grain_buf_, seg_buf_;
  BufferKey key_;
  bool uploaded_ = false;
  std::size_t n_grains_ = 0, n_contact_segs_ = 0;
};

} // namespace couette
