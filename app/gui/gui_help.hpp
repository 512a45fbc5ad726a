#pragma once
// Small widgets the panels share: a "(?)" marker with a tooltip, section titles, and the
// explanations of the colourings (the plots' are in render/plots: profile_plot_help).
#include "render/renderer.hpp"

namespace couette::app {

// A "(?)" after the last item; hovering it shows `text` (wrapped at ~35 characters' width).
void help_marker(const char* text);
// The same "(?)" where the cursor is (the caller places it, e.g. a plot's corner).
void help_mark(const char* text);
// Before a button labelled `next`: on the same line as the last item if it fits there, else on
// the next, so a row of buttons wraps instead of running off a narrow panel.
void same_line_if_fits(const char* next);
// A title and a rule (ImGui 1.86 has no SeparatorText).
void section(const char* label);
const char* colouring_help(Colouring);
// "1 h 20 min", "4 min", "35 s"
std::string duration_words(double seconds);

} // namespace couette::app
