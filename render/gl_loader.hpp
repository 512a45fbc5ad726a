#pragma once
// The GL of the program, behind this one seam. Natively: glad 2 (generated at build time), fed
// by whichever context creator is in use (GLFW or OSMesa), GL 3.3 core. In the browser
// (Emscripten): WebGL2 through its GLES 3.0 header, whose functions need no loading.
#ifdef __EMSCRIPTEN__
#include <GLES3/gl3.h>
#else
#include <glad/gl.h>
#endif

namespace couette {

#ifdef __EMSCRIPTEN__
using GlProcLoader = void* (*)(const char*);
// ImGui's OpenGL3 backend takes the version line alone.
inline constexpr const char* kGlslVersion = "#version 300 es";
// GLSL ES has no default precision for floats in fragment shaders.
inline constexpr const char* kShaderPreamble = "#version 300 es\nprecision highp float;\n";
#else
using GlProcLoader = GLADloadfunc;
inline constexpr const char* kGlslVersion = "#version 330 core";
inline constexpr const char* kShaderPreamble = "#version 330 core\n";
#endif

// Loads GL through `get_proc` on the current context; throws std::runtime_error on failure or
// when the context is older than 3.3 core. Nothing to load in the browser.
void load_gl(GlProcLoader get_proc);

} // namespace couette
