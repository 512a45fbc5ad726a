#include "render/texture.hpp"

#include "render/gl_loader.hpp"

namespace couette {

ImageTexture::ImageTexture() {
  GLuint t = 0;
  glGenTextures(1, &t);
  tex_ = t;
  glBindTexture(GL_TEXTURE_2D, tex_);
  // Magnified with nearest: a bin of the map stays a bin, not a blur of its neighbours.
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

ImageTexture::~ImageTexture() {
  GLuint t = tex_;
  glDeleteTextures(1, &t);
}

void ImageTexture::update(const RgbImage& img) {
  glBindTexture(GL_TEXTURE_2D, tex_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1); // rows of 3 bytes per pixel are not 4-aligned
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, img.width, img.height, 0, GL_RGB, GL_UNSIGNED_BYTE,
               img.rgb.data());
  w_ = img.width;
  h_ = img.height;
}

} // namespace couette
