#include "render/plot_image.hpp"

#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <stdexcept>

#include "render/gl_loader.hpp"
#include "render/image_io.hpp"
#include "render/offscreen.hpp"

namespace couette {

void write_plot_grid_png(const std::filesystem::path& png, const std::vector<PlotSpec>& plots,
                         int columns, const std::string& title, int width, int height) {
  OffscreenContext gl(width, height);
  ImGuiContext* previous = ImGui::GetCurrentContext();
  ImGuiContext* ctx = ImGui::CreateContext();
  ImGui::SetCurrentContext(ctx);
  struct Restore {
    ImGuiContext *ctx, *previous;
    ~Restore() {
      ImGui::SetCurrentContext(ctx);
      ImGui_ImplOpenGL3_Shutdown();
      ImGui::DestroyContext(ctx);
      ImGui::SetCurrentContext(previous);
    }
  };
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.LogFilename = nullptr;
  const PlotStyle style = load_plot_font(std::clamp(height / 60.0f, 12.0f, 32.0f));
  if (!ImGui_ImplOpenGL3_Init(kGlslVersion)) {
    ImGui::DestroyContext(ctx);
    ImGui::SetCurrentContext(previous);
    throw std::runtime_error("the ImGui OpenGL3 backend does not start on the offscreen context");
  }
  Restore restore{ctx, previous};
  io.DisplaySize = ImVec2(float(width), float(height));
  io.DisplayFramebufferScale = ImVec2(1, 1);
  io.DeltaTime = 1.0f / 30.0f;
  glViewport(0, 0, width, height);
  glClearColor(0.91f, 0.91f, 0.89f, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const float fs = style.font_size, m = 0.5f * fs, top = 2.0f * fs;
  dl->AddText(style.font ? style.font : ImGui::GetFont(), 1.2f * fs, ImVec2(m, 0.4f * fs),
              style.text, title.c_str());
  const int cols = std::max(1, columns), rows = std::max(1, int((plots.size() + cols - 1) / cols));
  const float pw = (float(width) - m) / float(cols), ph = (float(height) - top - m) / float(rows);
  for (std::size_t k = 0; k < plots.size(); ++k) {
    const float x = m + float(k % cols) * pw, y = top + float(k / cols) * ph;
    draw_plot(dl, ImVec2(x, y), ImVec2(pw - m, ph - m), plots[k], style);
  }
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  glFinish();
  write_png(png, gl.read());
}

} // namespace couette
