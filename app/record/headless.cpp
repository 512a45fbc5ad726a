#include "app/record/headless.hpp"

#include "render/layer_map_image.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

namespace couette::app {

void write_layer_map_png(const SnapshotLayerMap& m, const std::filesystem::path& file) {
  write_png(file, layer_map_image(m));
}

bool display_available() {
  const char* x = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (x && *x) || (w && *w);
}

void share_cores_with_software_gl() {
  // 0 makes llvmpipe rasterise on the drawing thread itself (no workers): on two cores the
  // drawing then stays on one and the simulation keeps the other; measured on this 2-core
  // machine it was also a little faster than one worker (8.7 s against 10.2 s for 101 frames).
  const unsigned n = std::thread::hardware_concurrency();
  const std::string threads = std::to_string(n > 2 ? n - 1 : 0);
  setenv("LP_NUM_THREADS", threads.c_str(), 0); // 0: a value the user set stays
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

AsyncRecorder::AsyncRecorder(const RecordOptions& o, std::size_t depth)
    : depth_(std::max<std::size_t>(1, depth)) {
  std::promise<void> ready;
  auto started = ready.get_future();
  // The GL context is made and used on the drawing thread only (a context is current in one
  // thread at a time). The promise moves into the thread: it must outlive its set_value().
  thread_ = std::thread([this, o, p = std::move(ready)]() mutable { loop(o, p); });
  try {
    started.get();
  } catch (...) {
    thread_.join();
    throw;
  }
}

AsyncRecorder::~AsyncRecorder() {
  try {
    finish();
  } catch (const std::exception& e) { std::fprintf(stderr, "couette: %s\n", e.what()); }
}

void AsyncRecorder::loop(const RecordOptions& o, std::promise<void>& ready) {
  std::optional<HeadlessRecorder> rec;
  try {
    rec.emplace(o);
  } catch (...) {
    ready.set_exception(std::current_exception());
    return;
  }
  ready.set_value();
  Snapshot s;
  for (;;) {
    {
      std::unique_lock lk(m_);
      cv_.wait(lk, [&] { return closing_ || !queue_.empty(); });
      if (queue_.empty()) break; // closing and drained
      s = std::move(queue_.front());
      queue_.pop_front();
    }
    cv_.notify_all(); // a slot is free
    const auto t0 = std::chrono::steady_clock::now();
    bool failed = false;
    try {
      if (!error_) rec->add(s); // after an error, frames are dropped until finish() reports it
    } catch (...) {
      std::lock_guard lk(m_);
      error_ = std::current_exception();
      failed = true;
    }
    std::lock_guard lk(m_);
    busy_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!failed && !error_) ++frames_;
  }
  try {
    rec->finish();
  } catch (...) {
    std::lock_guard lk(m_);
    if (!error_) error_ = std::current_exception();
  }
  rec.reset(); // GL objects and context go on the thread that made them
}

void AsyncRecorder::add(const Snapshot& s) {
  std::unique_lock lk(m_);
  cv_.wait(lk, [&] { return queue_.size() < depth_ || error_ || closing_; });
  if (error_) std::rethrow_exception(error_);
  if (closing_) throw std::logic_error("AsyncRecorder::add after finish");
  queue_.push_back(s);
  lk.unlock();
  cv_.notify_all();
}

int AsyncRecorder::finish() {
  {
    std::lock_guard lk(m_);
    if (finished_) return frames_;
    closing_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  std::lock_guard lk(m_);
  finished_ = true;
  if (error_) {
    auto e = error_;
    error_ = nullptr; // reported once
    std::rethrow_exception(e);
  }
  return frames_;
}

double AsyncRecorder::busy_seconds() const {
  std::lock_guard lk(m_);
  return busy_;
}

} // namespace couette::app
