#pragma once
// `couette gui --status-json FILE`: what the window shows, written every frame as one JSON
// object, for tests that drive the window with real input (tests/gui_classroom.sh) and check
// what each click or key did without reading pixels.
#include <filesystem>

#include <nlohmann/json.hpp>

namespace couette::app {

struct GuiState;

nlohmann::json status_json(const GuiState&);
// Atomic (temporary file, then rename): a reader never sees half a file.
void write_status_json(const GuiState&, const std::filesystem::path&);

} // namespace couette::app
