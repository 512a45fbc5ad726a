#pragma once
// An RGB picture as a GL texture, for ImGui::Image (the layer map panel). Needs the GL context
// current when created, updated and destroyed.
#include <cstdint>

#include "render/image_io.hpp"

namespace couette {

class ImageTexture {
public:
  ImageTexture();
  ~ImageTexture();
  ImageTexture(const ImageTexture&) = delete;
  ImageTexture& operator=(const ImageTexture&) = delete;
  void update(const RgbImage&);
  // What ImGui::Image takes (the GL name as an integer).
  std::uintptr_t id() const { return tex_; }
  int width() const { return w_; }
  int height() const { return h_; }

private:
  unsigned tex_ = 0;
  int w_ = 0, h_ = 0;
};

} // namespace couette
