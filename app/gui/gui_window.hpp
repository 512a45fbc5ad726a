#pragma once
// The window: GLFW, a GL 3.3 core context and Dear ImGui on it, set up and torn down in one
// place (as MuJoCo's simulate keeps its platform layer apart from its panels). The panels
// (app/gui_panels.hpp) draw between begin_frame() and end_frame().
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "render/plots.hpp"

struct GLFWwindow;

namespace couette::app {

class GuiWindow {
public:
  // Opens the window, or returns null after a one-line message on stderr (no display, no
  // GL 3.3 core). Throws if the ImGui backend does not start on the context.
  static std::unique_ptr<GuiWindow> open(int width, int height, bool vsync, float font_pixels = 16);
  ~GuiWindow();
  GuiWindow(const GuiWindow&) = delete;
  GuiWindow& operator=(const GuiWindow&) = delete;

  bool should_close() const;
  // Polls events, reads the sizes and starts an ImGui frame.
  void begin_frame();
  // Renders ImGui's draw data over whatever the caller drew. Does not swap (a screenshot or a
  // movie frame reads the back buffer first).
  void render_imgui();
  void swap();

  // Sizes of the current frame: window (ImGui) coordinates and framebuffer pixels.
  float width() const { return float(win_w_); }
  float height() const { return float(win_h_); }
  int fb_width() const { return fb_w_; }
  int fb_height() const { return fb_h_; }
  double px_scale() const { return win_w_ > 0 ? double(fb_w_) / win_w_ : 1.0; }
  const PlotStyle& style() const { return style_; }
  // Key presses since the last call, in order. Queued by a GLFW key callback, so taps shorter
  // than a frame are not lost at low frame rates (ImGui's per-frame key state drops a press
  // and release that fall within one frame).
  std::vector<int> take_key_presses() { return std::exchange(keys_, {}); }
  GLFWwindow* handle() const { return win_; }

private:
  GuiWindow() = default;
  struct GlfwLibrary;
  std::shared_ptr<GlfwLibrary> glfw_;
  GLFWwindow* win_ = nullptr;
  bool imgui_glfw_ = false, imgui_gl3_ = false;
  int win_w_ = 0, win_h_ = 0, fb_w_ = 0, fb_h_ = 0;
  PlotStyle style_;
  std::vector<int> keys_;
};

} // namespace couette::app
