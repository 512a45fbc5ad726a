#include "app/gui/gui_help.hpp"

#include <imgui.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace couette::app {

void help_marker(const char* text) {
  ImGui::SameLine();
  help_mark(text);
}

void help_mark(const char* text) {
  ImGui::TextDisabled("(?)");
  if (ImGui::IsItemHovered()) {
    ImGui::BeginTooltip();
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 35.0f);
    ImGui::TextUnformatted(text);
    ImGui::PopTextWrapPos();
    ImGui::EndTooltip();
  }
}

void same_line_if_fits(const char* next) {
  const ImGuiStyle& st = ImGui::GetStyle();
  const float w = ImGui::CalcTextSize(next, nullptr, true).x + 2 * st.FramePadding.x;
  const float right = ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x;
  if (ImGui::GetItemRectMax().x + st.ItemSpacing.x + w <= right) ImGui::SameLine();
}

void section(const char* label) {
  ImGui::Spacing();
  ImGui::TextDisabled("%s", label);
  ImGui::Separator();
}

const char* colouring_help(Colouring c) {
  switch (c) {
    case Colouring::Velocity:
      return "Velocity: each grain's v_theta (its velocity along the circle through it) over the "
             "wall's V_theta; "
             "|v| colours the speed instead. Measured: the grain's velocity at this instant. "
             "Reference: averaged over time it decays roughly exponentially from the inner wall "
             "(the dashed curve of the v_theta plot).";
    case Colouring::ForceChains:
      return "Force chains: each contact drawn as a segment whose width and shade grow with its "
             "normal force Fn over the mean <Fn>. "
             "Measured: the forces of the last step. "
             "Reference: the stresses they add up to obey sigma_rt = S (Ri/r)^2 (SPEC \"Reference "
             "relations\").";
    case Colouring::Mobilisation:
      return "Mobilisation: each contact coloured by |Ft| / (mu Fn), how close it is to sliding; "
             "sliding contacts in red, "
             "grains shaded by their fraction of sliding contacts. Measured: the contacts of the "
             "last step. "
             "Averaged over circles it is the sliding fraction M = Zs / Z, plotted against r "
             "in the expert view.";
    case Colouring::Spin:
      return "Spin: each grain's angular velocity omega (red one way, blue the other). "
             "Measured: at this instant. Reference: away from the first layers omega = "
             "-gamma_dot/2 (SPEC \"Reference relations\").";
    case Colouring::LocalOrder:
      return "Order: each grain's |psi_6|, the hexagonal order of its contact neighbours (1: a "
             "perfect hexagon; grey: fewer than "
             "two contacts). Measured: the contacts of the last step (sim/structure.hpp). Layers "
             "of ordered grains along the "
             "walls are the wall's structure.";
    case Colouring::Layer:
      return "Layer: each flowing grain's band of one diameter from the inner wall's surface, "
             "alternating shades. "
             "Measured: the grain's radius at this instant (sim/structure.hpp).";
  }
  return "";
}

std::string duration_words(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char b[64];
  if (s < 90) std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 5400) std::snprintf(b, sizeof b, "%.0f min", s / 60);
  else if (s < 48 * 3600)
    std::snprintf(b, sizeof b, "%.0f h %02.0f min", std::floor(s / 3600), std::fmod(s, 3600) / 60);
  else std::snprintf(b, sizeof b, "%.0f days", s / 86400);
  return b;
}

} // namespace couette::app
