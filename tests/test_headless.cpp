// Headless recording: frames and movie from snapshots on the OSMesa context.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "app/record/headless.hpp"
#include "tests/snapshot_fixtures.hpp"

using namespace couette;
namespace fs = std::filesystem;

TEST(HeadlessRecorder, WritesNumberedFramesAndAMovie) {
  const fs::path d = fs::temp_directory_path() / ("couette_headless_" + std::to_string(::getpid()));
  fs::remove_all(d);
  RecordOptions o;
  o.out_dir = d;
  o.movie = d / "movie.mp4";
  o.width = 320;
  o.height = 180;
  Snapshot s = fixtures::synthetic_annulus(8, 0.25);
  {
    HeadlessRecorder rec(o);
    for (int k = 0; k < 3; ++k) {
      s.time += 1;
      rec.add(s);
    }
    EXPECT_EQ(rec.finish(), 3);
  }
  for (int k = 0; k < 3; ++k) {
    const RgbImage img = read_png(PngSequence::frame_path(d, k));
    EXPECT_EQ(img.width, 320);
    EXPECT_EQ(img.height, 180);
  }
  EXPECT_FALSE(fs::exists(PngSequence::frame_path(d, 3)));
  EXPECT_GT(fs::file_size(d / "movie.mp4"), 0u);
  fs::remove_all(d);
}

TEST(HeadlessRecorder, MissingFfmpegFailsBeforeAnyFrame) {
  const fs::path d =
      fs::temp_directory_path() / ("couette_headless_noff_" + std::to_string(::getpid()));
  fs::remove_all(d);
  RecordOptions o;
  o.out_dir = d;
  o.movie = d / "movie.mp4";
  setenv("COUETTE_FFMPEG", "/nonexistent/ffmpeg", 1);
  EXPECT_THROW(HeadlessRecorder rec(o), std::runtime_error);
  unsetenv("COUETTE_FFMPEG");
  EXPECT_FALSE(fs::exists(PngSequence::frame_path(d, 0)));
  fs::remove_all(d);
}

TEST(AsyncRecorder, KeepsEveryFrameInOrderAndReportsSetupErrorsAtOnce) {
  const fs::path d = fs::temp_directory_path() / ("couette_async_" + std::to_string(::getpid()));
  fs::remove_all(d);
  RecordOptions o;
  o.out_dir = d;
  o.width = 96;
  o.height = 64;
  Snapshot s = fixtures::synthetic_annulus(8, 0.25);
  {
    AsyncRecorder rec(o, 1); // a queue of one: the producer waits, no frame is dropped
    for (int k = 0; k < 6; ++k) rec.add(s);
    EXPECT_EQ(rec.finish(), 6);
    EXPECT_GT(rec.busy_seconds(), 0.0);
  }
  for (int k = 0; k < 6; ++k) EXPECT_EQ(read_png(PngSequence::frame_path(d, k)).width, 96);
  EXPECT_FALSE(fs::exists(PngSequence::frame_path(d, 6)));
  o.movie = d / "m.mp4";
  setenv("COUETTE_FFMPEG", "/nonexistent/ffmpeg", 1);
  EXPECT_THROW(AsyncRecorder rec(o), std::runtime_error);
  unsetenv("COUETTE_FFMPEG");
  fs::remove_all(d);
}
