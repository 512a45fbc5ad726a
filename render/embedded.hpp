#pragma once
// Files (the GLSL shaders) compiled into the binary by cmake/embed_files.cmake.
#include <cstddef>
#include <span>
#include <string_view>

namespace couette::embedded {

struct File {
  const char* name;
  const char* data;
  std::size_t size;
};

std::span<const File> all();

// The text of an embedded file by its base name; empty when there is none.
inline std::string_view find(std::string_view name) {
  for (const File& f : all())
    if (name == f.name) return {f.data, f.size};
  return {};
}

} // namespace couette::embedded
