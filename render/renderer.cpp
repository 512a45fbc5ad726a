#include "render/renderer.hpp"

#include <algorithm>
#include <initializer_list>
#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/embedded.hpp"
#include "render/gl_loader.hpp"

namespace couette {

#ifdef __EMSCRIPTEN__
void load_gl(GlProcLoader) {}
#else
void load_gl(GlProcLoader get_proc) {
  const int version = gladLoadGL(get_proc);
  if (version == 0) throw std::runtime_error("could not load the OpenGL functions");
  const int major = GLAD_VERSION_MAJOR(version), minor = GLAD_VERSION_MINOR(version);
  if (major < 3 || (major == 3 && minor < 3))
    throw std::runtime_error("OpenGL 3.3 core is needed, the context offers " +
                             std::to_string(major) + "." + std::to_string(minor));
}
#endif

namespace {
// Every colouring once: its name, then the other spellings it answers to.
struct ColouringName {
  Colouring c;
  std::vector<const char*> names;
};
const std::vector<ColouringName>& colouring_names() {
  static const std::vector<ColouringName> names = {
      {Colouring::Velocity, {"velocity"}},
      {Colouring::ForceChains, {"forces", "contacts", "force-chains"}},
      {Colouring::Mobilisation, {"mobilisation", "mobilization", "friction"}},
      {Colouring::Spin, {"spin"}},
      {Colouring::LocalOrder, {"order", "psi6"}},
      {Colouring::Layer, {"layer", "layers"}},
  };
  return names;
}
} // namespace

const char* to_string(Colouring c) {
  for (const auto& n : colouring_names())
    if (n.c == c) return n.names.front();
  return "?";
}

std::string colouring_list() {
  std::string list;
  for (const auto& n : colouring_names())
    list += std::string(list.empty() ? "" : ", ") + n.names.front();
  return list;
}

Colouring colouring_from_string(const std::string& s) {
  for (const auto& n : colouring_names())
    for (const char* name : n.names)
      if (s == name) return n.c;
  throw std::runtime_error("unknown colouring '" + s + "' (expected one of " + colouring_list() +
                           ")");
}

// ---------------------------------------------------------------------------------------------
// View

namespace {
void rotate(double a, double& x, double& y) {
  const double c = std::cos(a), s = std::sin(a);
  const double X = c * x - s * y, Y = s * x + c * y;
  x = X;
  y = Y;
}
} // namespace

void View::world_at(double px, double py_down, double& wx, double& wy) const {
  double ux = cx, uy = cy;
  rotate(rotation, ux, uy);
  ux += (px - 0.5 * width) / pixels_per_unit;
  uy += (0.5 * height - py_down) / pixels_per_unit;
  rotate(-rotation, ux, uy);
  wx = ux;
  wy = uy;
}

void View::pixel_of(double wx, double wy, double& px, double& py_down) const {
  double ux = wx, uy = wy, vx = cx, vy = cy;
  rotate(rotation, ux, uy);
  rotate(rotation, vx, vy);
  px = 0.5 * width + (ux - vx) * pixels_per_unit;
  py_down = 0.5 * height - (uy - vy) * pixels_per_unit;
}

void View::pan_pixels(double dx, double dy_down) {
  double ux = -dx / pixels_per_unit, uy = dy_down / pixels_per_unit;
  rotate(-rotation, ux, uy);
  cx += ux;
  cy += uy;
}

void View::zoom_about(double factor, double px, double py_down) {
  double wx, wy;
  world_at(px, py_down, wx, wy);
  pixels_per_unit = std::clamp(pixels_per_unit * factor, 1e-3, 1e5);
  // Put (wx, wy) back under the same pixel.
  double ux = wx, uy = wy;
  rotate(rotation, ux, uy);
  ux -= (px - 0.5 * width) / pixels_per_unit;
  uy -= (0.5 * height - py_down) / pixels_per_unit;
  rotate(-rotation, ux, uy);
  cx = ux;
  cy = uy;
}

namespace {
double sector_angle(const Snapshot& s) {
  return 2 * std::numbers::pi * (s.sector > 0 && s.sector <= 1 ? s.sector : 1.0);
}
bool whole_ring_shown(const Snapshot& s, bool replicate) {
  return replicate || is_full_ring(s.sector);
}
} // namespace

View fit_view(const Snapshot& s, int x, int y, int width, int height, bool replicate) {
  View v;
  v.x = x;
  v.y = y;
  v.width = std::max(width, 1);
  v.height = std::max(height, 1);
  // A margin of one wall grain radius plus a little air around the picture.
  constexpr double pad = 0.8, fill = 0.97;
  double xmin, xmax, ymin, ymax;
  if (s.annular && s.Ro > 0) {
    if (whole_ring_shown(s, replicate)) {
      v.rotation = 0;
      xmin = ymin = -(s.Ro + pad);
      xmax = ymax = s.Ro + pad;
    } else {
      const double th = sector_angle(s);
      v.rotation = std::numbers::pi / 2 - th / 2; // bisector straight up
      xmin = ymin = 1e300;
      xmax = ymax = -1e300;
      for (double rr : {std::max(s.Ri - pad, 0.0), s.Ro + pad})
        for (int k = 0; k <= 64; ++k) {
          double px = rr * std::cos(th * k / 64), py = rr * std::sin(th * k / 64);
          rotate(v.rotation, px, py);
          xmin = std::min(xmin, px);
          xmax = std::max(xmax, px);
          ymin = std::min(ymin, py);
          ymax = std::max(ymax, py);
        }
    }
  } else if (s.xmax > s.xmin && s.ymax > s.ymin) {
    xmin = s.xmin - pad;
    xmax = s.xmax + pad;
    ymin = s.ymin - pad;
    ymax = s.ymax + pad;
  } else {
    xmin = ymin = -1;
    xmax = ymax = 1;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      xmin = std::min<double>(xmin, s.x[i] - s.r[i]);
      xmax = std::max<double>(xmax, s.x[i] + s.r[i]);
      ymin = std::min<double>(ymin, s.y[i] - s.r[i]);
      ymax = std::max<double>(ymax, s.y[i] + s.r[i]);
    }
  }
  v.pixels_per_unit = fill * std::min(v.width / (xmax - xmin), v.height / (ymax - ymin));
  // The box centre is in the rotated frame; bring it back to the world.
  double ccx = 0.5 * (xmin + xmax), ccy = 0.5 * (ymin + ymax);
  rotate(-v.rotation, ccx, ccy);
  v.cx = ccx;
  v.cy = ccy;
  return v;
}

View inner_wall_view(const Snapshot& s, int x, int y, int width, int height, double layers) {
  if (!s.annular || s.Ri <= 0) return fit_view(s, x, y, width, height, false);
  View v;
  v.x = x;
  v.y = y;
  v.width = std::max(width, 1);
  v.height = std::max(height, 1);
  const double mid = is_full_ring(s.sector) ? std::numbers::pi / 2 : sector_angle(s) / 2;
  v.rotation = std::numbers::pi / 2 - mid; // radial direction straight up
  // From just inside the wall grains (Ri - 1/2) to `layers` diameters out.
  const double r0 = s.Ri - 1.0, r1 = s.Ri + layers;
  v.cx = 0.5 * (r0 + r1) * std::cos(mid);
  v.cy = 0.5 * (r0 + r1) * std::sin(mid);
  v.pixels_per_unit = v.height / (r1 - r0);
  return v;
}

// ---------------------------------------------------------------------------------------------
// Colours

namespace {
constexpr Rgb wall_colour{0, 0, 0};
constexpr Rgb plain_grain{0.86f, 0.86f, 0.84f};
constexpr Rgb sliding_grain{0.96f, 0.55f, 0.12f};

float percentile_abs(const Snapshot& s, const std::vector<float>& v, double q) {
  std::vector<float> a;
  a.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    if (s.kind[i] == GrainKind::Free && std::isfinite(v[i])) a.push_back(std::fabs(v[i]));
  if (a.empty()) return 0;
  const std::size_t k = std::min(a.size() - 1, std::size_t(q * double(a.size())));
  std::nth_element(a.begin(), a.begin() + std::ptrdiff_t(k), a.end());
  return a[k];
}
} // namespace

std::vector<std::uint32_t> Renderer::grain_colours(const Snapshot& s, const DrawOptions& o,
                                                   Legend* legend_out) {
  const std::size_t n = s.x.size();
  std::vector<std::uint32_t> out(n, pack_rgba(plain_grain));
  Legend lg;
  auto has = [n](const std::vector<float>& v) { return v.size() == n; };
  switch (o.colouring) {
    case Colouring::Velocity: {
      const bool theta = o.velocity_theta && s.annular;
      double V = std::fabs(s.V_theta);
      const bool by_max = V <= 0;
      if (by_max && has(s.vx) && has(s.vy)) {
        // No wall drive (e.g. a box scene): scale by the fastest grain instead.
        for (std::size_t i = 0; i < n; ++i) V = std::max<double>(V, std::hypot(s.vx[i], s.vy[i]));
      }
      if (V <= 0) V = 1;
      const float dec = std::max(o.log_decades, 0.5f);
      lg.map = ColorMap::Viridis;
      lg.title = theta ? "v_theta / V_theta" : by_max ? "|v| / max |v|" : "|v| / V_theta";
      lg.title_unicode = theta ? "v\u03b8 / V\u03b8" : by_max ? "|v| / max |v|" : "|v| / V\u03b8";
      lg.log = o.velocity_log;
      lg.lo = o.velocity_log ? -dec : 0.0f;
      lg.hi = o.velocity_log ? 0.0f : 1.0f;
      if (has(s.vx) && has(s.vy))
        for (std::size_t i = 0; i < n; ++i) {
          double q;
          if (theta) {
            const double rr = std::hypot(s.x[i], s.y[i]);
            q = rr > 0 ? (s.x[i] * s.vy[i] - s.y[i] * s.vx[i]) / rr / V : 0;
            if (s.V_theta < 0) q = -q;
          } else {
            q = std::hypot(s.vx[i], s.vy[i]) / V;
          }
          float t = o.velocity_log
                        ? (float(std::log10(std::max(q, std::pow(10.0, -dec)))) + dec) / dec
                        : float(q);
          out[i] = pack_rgba(sample(ColorMap::Viridis, t));
        }
      break;
    }
    case Colouring::ForceChains: {
      lg.map = ColorMap::Magma;
      lg.title = "Fn / <Fn>";
      lg.lo = 0;
      lg.hi = 3;
      lg.t_lo = 0.72f;
      lg.t_hi = 0.12f;
      break;
    }
    case Colouring::Mobilisation: {
      lg.map = ColorMap::Viridis;
      lg.title = "|Ft| / (mu Fn)";
      lg.title_unicode = "|Ft| / (\u03bc Fn)";
      lg.sliding_swatch = true;
      if (has(s.sliding_fraction))
        for (std::size_t i = 0; i < n; ++i)
          out[i] = pack_rgba(
              mix(plain_grain, sliding_grain, std::clamp(s.sliding_fraction[i], 0.0f, 1.0f)));
      break;
    }
    case Colouring::Spin: {
      float range = o.spin_range;
      if (!(range > 0) && has(s.spin)) range = percentile_abs(s, s.spin, 0.98);
      if (!(range > 0)) range = 1;
      lg.map = ColorMap::CoolWarm;
      lg.title = "spin (counter-clockwise > 0)";
      lg.title_unicode = "spin \u03c9 (counter-clockwise > 0)";
      lg.lo = -range;
      lg.hi = range;
      if (has(s.spin))
        for (std::size_t i = 0; i < n; ++i)
          out[i] = pack_rgba(sample(ColorMap::CoolWarm, 0.5f + 0.5f * s.spin[i] / range));
      break;
    }
    case Colouring::LocalOrder: {
      // Rattlers (fewer than two contacts, order -1) keep the plain grain colour.
      lg.map = ColorMap::Viridis;
      lg.title = "|psi_6| of contact neighbours";
      lg.title_unicode = "|ψ₆| of contact neighbours";
      if (has(s.order))
        for (std::size_t i = 0; i < n; ++i)
          if (s.order[i] >= 0) out[i] = pack_rgba(sample(ColorMap::Viridis, s.order[i]));
      break;
    }
    case Colouring::Layer: {
      // Layers 1 .. kLayerColours in steps of the map; farther grains keep the plain colour.
      lg.map = ColorMap::Viridis;
      lg.title = "layer (bands of 1 d from the inner wall)";
      lg.lo = 1;
      lg.hi = float(kLayerColours);
      if (s.layer.size() == n)
        for (std::size_t i = 0; i < n; ++i)
          if (s.layer[i] >= 1 && s.layer[i] <= kLayerColours)
            out[i] = pack_rgba(layer_colour(s.layer[i]));
      break;
    }
  }
  lg.wall_swatch = false;
  if (s.kind.size() == n)
    for (std::size_t i = 0; i < n; ++i)
      if (s.kind[i] != GrainKind::Free) out[i] = pack_rgba(wall_colour), lg.wall_swatch = true;
  if (legend_out) *legend_out = lg;
  return out;
}

// ---------------------------------------------------------------------------------------------
// GL objects

namespace {
// Each shader file starts with its version line for GL 3.3 core, the only one a reader sees; the
// platform's own preamble (gl_loader.hpp) replaces it, so one source serves GL and GLSL ES.
GLuint compile(GLenum type, const char* name) {
  std::string_view src = embedded::find(name);
  if (src.empty()) throw std::runtime_error(std::string("shader ") + name + " is not embedded");
  if (src.starts_with("#version")) src.remove_prefix(std::min(src.size(), src.find('\n') + 1));
  const GLuint sh = glCreateShader(type);
  const char* texts[2] = {kShaderPreamble, src.data()};
  const GLint lens[2] = {GLint(std::strlen(kShaderPreamble)), GLint(src.size())};
  glShaderSource(sh, 2, texts, lens);
  glCompileShader(sh);
  GLint ok = 0;
  glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(sh, sizeof log - 1, nullptr, log);
    glDeleteShader(sh);
    throw std::runtime_error(std::string("shader ") + name + " does not compile: " + log);
  }
  return sh;
}

GLuint link(const char* vert, const char* frag) {
  const GLuint v = compile(GL_VERTEX_SHADER, vert), f = compile(GL_FRAGMENT_SHADER, frag);
  const GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetProgramInfoLog(p, sizeof log - 1, nullptr, log);
    glDeleteProgram(p);
    throw std::runtime_error(std::string("shaders ") + vert + " + " + frag +
                             " do not link: " + log);
  }
  return p;
}

// Grain instance: x, y, radius (floats) and RGBA bytes. Segment: x0, y0, x1, y1, half width, RGBA.
constexpr int grain_floats = 4, seg_floats = 6;
// One per-instance attribute: `size` values of `type` (bytes are normalised to [0, 1]), at
// `offset_floats` floats into the instance's record.
struct InstanceAttrib {
  GLint size;
  GLenum type;
  std::size_t offset_floats;
};

// A vertex array that draws the unit quad (attribute 0) once per record of `instances`, whose
// fields are attributes 1, 2, ... in the order given.
GLuint instanced_vao(GLuint quad, GLuint instances, GLsizei stride,
                     std::initializer_list<InstanceAttrib> attribs) {
  GLuint vao = 0;
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glBindBuffer(GL_ARRAY_BUFFER, quad);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindBuffer(GL_ARRAY_BUFFER, instances);
  GLuint index = 1;
  for (const InstanceAttrib& at : attribs) {
    glEnableVertexAttribArray(index);
    glVertexAttribPointer(index, at.size, at.type, at.type == GL_UNSIGNED_BYTE ? GL_TRUE : GL_FALSE,
                          stride, reinterpret_cast<void*>(at.offset_floats * sizeof(float)));
    glVertexAttribDivisor(index, 1);
    ++index;
  }
  return vao;
}

} // namespace

struct Renderer::Gl {
  GLuint grain_prog = 0, seg_prog = 0;
  GLuint quad = 0, grain_vbo = 0, seg_vbo = 0, grain_vao = 0, seg_vao = 0;
  GLint g_mat = -1, g_ppu = -1, g_outline = -1, g_shade = -1, s_mat = -1, s_ppu = -1;
};

Renderer::Renderer() : gl_(new Gl) {
  try {
    gl_->grain_prog = link("grains.vert", "grains.frag");
    gl_->seg_prog = link("segments.vert", "segments.frag");
  } catch (...) {
    if (gl_->grain_prog) glDeleteProgram(gl_->grain_prog);
    delete gl_;
    throw;
  }
  Gl& g = *gl_;
  g.g_mat = glGetUniformLocation(g.grain_prog, "world_to_clip");
  g.g_ppu = glGetUniformLocation(g.grain_prog, "pixels_per_unit");
  g.g_outline = glGetUniformLocation(g.grain_prog, "outline_px");
  g.g_shade = glGetUniformLocation(g.grain_prog, "outline_shade");
  g.s_mat = glGetUniformLocation(g.seg_prog, "world_to_clip");
  g.s_ppu = glGetUniformLocation(g.seg_prog, "pixels_per_unit");

  const float corners[8] = {-1, -1, 1, -1, -1, 1, 1, 1}; // a triangle strip
  glGenBuffers(1, &g.quad);
  glBindBuffer(GL_ARRAY_BUFFER, g.quad);
  glBufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
  glGenBuffers(1, &g.grain_vbo);
  glGenBuffers(1, &g.seg_vbo);

  g.grain_vao = instanced_vao(g.quad, g.grain_vbo, grain_floats * sizeof(float),
                              {{3, GL_FLOAT, 0}, {4, GL_UNSIGNED_BYTE, 3}});
  g.seg_vao = instanced_vao(g.quad, g.seg_vbo, seg_floats * sizeof(float),
                            {{4, GL_FLOAT, 0}, {1, GL_FLOAT, 4}, {4, GL_UNSIGNED_BYTE, 5}});
  glBindVertexArray(0);
}

Renderer::~Renderer() {
  Gl& g = *gl_;
  glDeleteVertexArrays(1, &g.grain_vao);
  glDeleteVertexArrays(1, &g.seg_vao);
  glDeleteBuffers(1, &g.quad);
  glDeleteBuffers(1, &g.grain_vbo);
  glDeleteBuffers(1, &g.seg_vbo);
  glDeleteProgram(g.grain_prog);
  glDeleteProgram(g.seg_prog);
  delete gl_;
}

namespace {
void push_u32(std::vector<float>& buf, std::uint32_t v) {
  float f;
  static_assert(sizeof f == sizeof v);
  std::memcpy(&f, &v, sizeof f);
  buf.push_back(f);
}

// Column-major 3x3 for glUniformMatrix3fv: clip = scale * (R(view) R(copy) p - R(view) c).
void world_to_clip(const View& v, double copy_angle, float m[9]) {
  const double a = v.rotation + copy_angle;
  const double c = std::cos(a), s = std::sin(a);
  double ccx = v.cx, ccy = v.cy;
  rotate(v.rotation, ccx, ccy);
  const double sx = 2 * v.pixels_per_unit / v.width, sy = 2 * v.pixels_per_unit / v.height;
  m[0] = float(sx * c);
  m[1] = float(sy * s);
  m[2] = 0;
  m[3] = float(-sx * s);
  m[4] = float(sy * c);
  m[5] = 0;
  m[6] = float(-sx * ccx);
  m[7] = float(-sy * ccy);
  m[8] = 1;
}
// A segment of the contact and seam layer: ends, half width, colour.
void push_seg(std::vector<float>& buf, float x0, float y0, float x1, float y1, float hw,
              std::uint32_t rgba) {
  buf.insert(buf.end(), {x0, y0, x1, y1, hw});
  push_u32(buf, rgba);
}

// Contacts (only the colourings that show them), weak ones first so strong ones lie on top.
void contact_segments(const Snapshot& s, const DrawOptions& o, const Legend& legend,
                      std::vector<float>& buf) {
  if (o.colouring == Colouring::ForceChains) {
    double scale = o.force_scale;
    if (!(scale > 0)) {
      double sum = 0;
      std::size_t k = 0;
      for (const auto& c : s.contacts)
        if (c.fn > 0) sum += c.fn, ++k;
      scale = k ? sum / double(k) : 1.0;
    }
    std::vector<std::pair<float, const SnapshotContact*>> order;
    order.reserve(s.contacts.size());
    for (const auto& c : s.contacts)
      if (c.fn > 0) order.push_back({float(c.fn / scale), &c});
    std::sort(order.begin(), order.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [q, c] : order) {
      const float u = std::clamp(q / legend.hi, 0.0f, 1.0f);
      const Rgb col = sample(legend.map, legend.t_lo + (legend.t_hi - legend.t_lo) * u);
      // Width grows with the force, so chains stand out by shape as well as by shade.
      const float hw = std::clamp(0.025f + 0.05f * q, 0.025f, 0.2f);
      push_seg(buf, c->x0, c->y0, c->x1, c->y1, hw,
               pack_rgba(col, 0.3f + 0.7f * std::min(q, 1.0f)));
    }
  } else if (o.colouring == Colouring::Mobilisation) {
    for (int pass = 0; pass < 2; ++pass)
      for (const auto& c : s.contacts) {
        if (c.sliding != (pass == 1)) continue;
        if (c.sliding) push_seg(buf, c.x0, c.y0, c.x1, c.y1, 0.11f, pack_rgba(sliding_colour));
        else
          push_seg(buf, c.x0, c.y0, c.x1, c.y1, 0.07f,
                   pack_rgba(sample(ColorMap::Viridis, c.mobilised), 0.9f));
      }
  }
}

// The simulated sector's seam lines.
void sector_edge_segments(const Snapshot& s, const DrawOptions& o, std::vector<float>& buf) {
  if (o.sector_edges && s.annular && !is_full_ring(s.sector) && s.Ro > 0) {
    const double th = sector_angle(s);
    for (double a : {0.0, th}) {
      const float c = float(std::cos(a)), sn = float(std::sin(a));
      const float r0 = float(s.Ri - 0.6), r1 = float(s.Ro + 0.6);
      push_seg(buf, r0 * c, r0 * sn, r1 * c, r1 * sn, 0.05f,
               pack_rgba({0.35f, 0.35f, 0.38f}, 0.7f));
    }
  }
}
} // namespace

// The grains' and segments' instance data of a snapshot, uploaded once: a frame that shows the
// same snapshot with the same options (paused, or drawn faster than the simulation publishes)
// draws the buffers already on the GPU.
void Renderer::fill_buffers(const Snapshot& s, const DrawOptions& o) {
  const BufferKey key{s.x.data(),        s.step,        s.time,       s.x.size(),
                      s.contacts.size(), s.V_theta,     o.colouring,  o.velocity_theta,
                      o.velocity_log,    o.log_decades, o.spin_range, o.force_scale,
                      o.sector_edges};
  if (uploaded_ && key == key_) return;
  key_ = key, uploaded_ = true;
  Gl& g = *gl_;
  const std::size_t n = std::min({s.x.size(), s.y.size(), s.r.size()});
  n_grains_ = n;
  const std::vector<std::uint32_t> colours = grain_colours(s, o, &legend_);

  grain_buf_.clear();
  grain_buf_.reserve(n * grain_floats);
  for (std::size_t i = 0; i < n; ++i) {
    grain_buf_.push_back(s.x[i]);
    grain_buf_.push_back(s.y[i]);
    grain_buf_.push_back(s.r[i]);
    push_u32(grain_buf_, colours[i]);
  }

  seg_buf_.clear();
  contact_segments(s, o, legend_, seg_buf_);
  n_contact_segs_ = seg_buf_.size() / seg_floats;
  sector_edge_segments(s, o, seg_buf_);
  glBindBuffer(GL_ARRAY_BUFFER, g.grain_vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(grain_buf_.size() * sizeof(float)), grain_buf_.data(),
               GL_STREAM_DRAW);
  if (!seg_buf_.empty()) {
    glBindBuffer(GL_ARRAY_BUFFER, g.seg_vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(seg_buf_.size() * sizeof(float)), seg_buf_.data(),
                 GL_STREAM_DRAW);
  }
}

void Renderer::draw(const Snapshot& s, const View& v, const DrawOptions& o) {
  Gl& g = *gl_;
  fill_buffers(s, o);
  const std::size_t n = n_grains_, n_contact_segs = n_contact_segs_;
  glViewport(v.x, v.y, v.width, v.height);
  glEnable(GL_SCISSOR_TEST);
  glScissor(v.x, v.y, v.width, v.height);
  glClearColor(o.background.r, o.background.g, o.background.b, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);

  const bool ring = s.annular && !is_full_ring(s.sector) && o.replicate;
  const int copies = ring ? std::max(1, int(std::lround(1.0 / s.sector))) : 1;
  const double th = sector_angle(s);
  float m[9];

  glUseProgram(g.grain_prog);
  glUniform1f(g.g_ppu, float(v.pixels_per_unit));
  glUniform1f(g.g_outline, float(std::clamp(0.07 * v.pixels_per_unit, 0.0, 1.6)));
  glUniform1f(g.g_shade, 0.62f);
  glBindVertexArray(g.grain_vao);
  // The whole ring: the sector's one buffer, uploaded once, drawn once per rotated copy. One
  // instanced draw of every copy (items interleaved with copies through the attribute divisor)
  // was tried and cost llvmpipe more: 61 against 54 ms of CPU a frame for R25's force chains,
  // the same for velocity (couette_bench_render, ring:1, three runs each).
  for (int k = 0; k < copies; ++k) {
    world_to_clip(v, k * th, m);
    glUniformMatrix3fv(g.g_mat, 1, GL_FALSE, m);
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(n));
  }

  const std::size_t n_segs = seg_buf_.size() / seg_floats;
  if (n_segs) {
    glUseProgram(g.seg_prog);
    glUniform1f(g.s_ppu, float(v.pixels_per_unit));
    glBindVertexArray(g.seg_vao);
    for (int k = 0; k < copies; ++k) {
      world_to_clip(v, k * th, m);
      glUniformMatrix3fv(g.s_mat, 1, GL_FALSE, m);
      // The seam lines belong to the simulated sector only, so copies are told apart.
      const std::size_t count = k == 0 ? n_segs : n_contact_segs;
      if (count) glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(count));
    }
  }
  glBindVertexArray(0);
  glUseProgram(0);
  glDisable(GL_SCISSOR_TEST);
}

} // namespace couette
