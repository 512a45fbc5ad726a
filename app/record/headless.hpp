#pragma once
// Frames and movies without a display: the window's renderer and shaders on an OSMesa context.
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "render/frame.hpp"
#include "sim/snapshot.hpp"
#include "render/image_io.hpp"
#include "render/offscreen.hpp"

namespace couette::app {

struct RecordOptions {
  std::filesystem::path out_dir; // PNG frames go to out_dir/frames/frame_000000.png, ...
  bool frames = true;            // write the PNG frames
  std::filesystem::path movie;   // empty: no movie; else an .mp4 fed to ffmpeg frame by frame
  int width = 1280, height = 720;
  double fps = 30;
  FrameOptions frame; // colouring, plots panel, title, zoom
};

// layer_map.png of `couette run --layer-map`: the picture of render/layer_map_image.
void write_layer_map_png(const SnapshotLayerMap&, const std::filesystem::path&);

// True when a window can be opened (DISPLAY or WAYLAND_DISPLAY is set).
bool display_available();

// Mesa's software rasteriser (llvmpipe, used by OSMesa and under Xvfb) starts one thread per
// core; the simulation thread then competes with it for every core. Unless LP_NUM_THREADS is
// already set, this leaves one core to the simulation. Must run before any GL library creates
// a context.
void share_cores_with_software_gl();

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

// A HeadlessRecorder on a thread of its own: the stepping thread hands a snapshot over and goes
// on stepping while earlier frames are drawn and encoded, so on two cores the drawing costs the
// simulation little. Every frame is kept: when `depth` snapshots are waiting, add() waits.
class AsyncRecorder {
public:
  // Starts the drawing thread and waits until its recorder exists: whatever HeadlessRecorder's
  // constructor throws (ffmpeg missing, no OSMesa) is thrown here, before the run starts.
  explicit AsyncRecorder(const RecordOptions&, std::size_t depth = 2);
  ~AsyncRecorder(); // finishes, reporting a late error on stderr only
  AsyncRecorder(const AsyncRecorder&) = delete;
  AsyncRecorder& operator=(const AsyncRecorder&) = delete;

  // Queues a copy of the snapshot. Throws the error the drawing thread met, if any.
  void add(const Snapshot&);
  // Waits until every queued frame is written, closes the movie; returns the frame count.
  // Throws the drawing thread's error, if any.
  int finish();
  // Seconds the drawing thread spent drawing and writing frames (not waiting).
  double busy_seconds() const;

private:
  void loop(const RecordOptions&, std::promise<void>& ready);
  std::size_t depth_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::deque<Snapshot> queue_;
  bool closing_ = false, finished_ = false;
  std::exception_ptr error_;
  int frames_ = 0;
  double busy_ = 0;
  std::thread thread_;
};

} // namespace couette::app
