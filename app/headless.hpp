#pragma once
// Frames and movies without a display: the window's renderer and shaders on an OSMesa context.
#include <filesystem>
#include <memory>
#include <optional>

#include "render/frame.hpp"
#include "render/image_io.hpp"
#include "render/offscreen.hpp"

namespace couette {

struct RecordOptions {
  std::filesystem::path out_dir; // PNG frames go to out_dir/frames/frame_000000.png, ...
  bool frames = true;            // write the PNG frames
  std::filesystem::path movie;   // empty: no movie; else an .mp4 fed to ffmpeg frame by frame
  int width = 1280, height = 720;
  double fps = 30;
  FrameOptions frame;            // colouring, plots panel, title, zoom
};

// True when a window can be opened (DISPLAY or WAYLAND_DISPLAY is set).
bool display_available();

class HeadlessRecorder {
public:
  // Everything that can fail before the run does fail here, with a one-line
  // std::runtime_error: ffmpeg missing, output folder not writable, no OSMesa GL 3.3.
  explicit HeadlessRecorder(const RecordOptions&);
  ~HeadlessRecorder();
  // Draws one frame of `s` and writes it (PNG and/or movie). Throws on a write error.
  void add(const Snapshot& s);
  // Closes the movie (waits for ffmpeg); returns the number of frames. Throws if ffmpeg failed.
  int finish();
  int frames() const { return frames_; }
  // The last frame drawn, e.g. for a final screenshot.
  RgbImage last_frame() const { return ctx_->read(); }

private:
  RecordOptions opt_;
  std::unique_ptr<MovieWriter> movie_;
  std::unique_ptr<OffscreenContext> ctx_;
  std::unique_ptr<FrameComposer> composer_;
  std::optional<PngSequence> pngs_;
  int frames_ = 0;
};

} // namespace couette
