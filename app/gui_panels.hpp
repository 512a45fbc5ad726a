#pragma once
// The window's panels, one function each (one file each: app/panel_*.cpp), drawn every frame
// between GuiWindow::begin_frame and render_imgui. They read the snapshot in GuiState and
// queue intents on its SimThread; none touches the World.
#include "app/gui_state.hpp"

namespace couette {

class Renderer;

GuiLayout gui_layout(const GuiState&, float W, float H, int fb_w, int fb_h, double px_scale);

// Left column: play/step/reset, drive sliders, scene picker, colouring, view, output buttons
// and the status (one ImGui window).
void controls_panel(GuiState&, const GuiLayout&);
void output_panel(GuiState&, const GuiLayout&);
void status_panel(GuiState&);
// Right column: the radial profiles.
void plots_panel(GuiState&, const GuiLayout&, const PlotStyle&);
// The grains between: view framing, pan and zoom with the mouse, legend and caption.
void grains_view(GuiState&, const GuiLayout&, const Renderer&, const PlotStyle&);
// Keyboard shortcuts (not while a text field or slider has the keyboard).
void handle_keys(GuiState&);

// Movie frames and screenshots after the frame is drawn (reads the back buffer).
void record_outputs(GuiState&, const GuiLayout&, bool last_frame);

} // namespace couette
