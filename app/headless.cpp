#include "app/headless.hpp"

#include <cstdlib>
#include <stdexcept>

namespace couette {

bool display_available() {
  const char* x = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (x && *x) || (w && *w);
}

HeadlessRecorder::HeadlessRecorder(const RecordOptions& o) : opt_(o) {
  if (o.width < 16 || o.height < 16) throw std::runtime_error("frame size must be at least 16x16");
  // The movie first: a missing ffmpeg must stop the run before any work is done.
  if (!o.movie.empty()) movie_ = std::make_unique<MovieWriter>(o.movie, o.width, o.height, o.fps);
  if (o.frames) pngs_.emplace(o.out_dir);
  ctx_ = std::make_unique<OffscreenContext>(o.width, o.height);
  composer_ = std::make_unique<FrameComposer>(o.height);
}

HeadlessRecorder::~HeadlessRecorder() {
  // The composer's GL objects must go while their context is still alive.
  composer_.reset();
  ctx_.reset();
}

void HeadlessRecorder::add(const Snapshot& s) {
  ctx_->make_current();
  composer_->draw(s, opt_.frame, opt_.width, opt_.height);
  const RgbImage img = ctx_->read();
  if (pngs_) pngs_->write(img);
  if (movie_) movie_->write(img);
  ++frames_;
}

int HeadlessRecorder::finish() {
  if (movie_) movie_->close();
  return frames_;
}

} // namespace couette
