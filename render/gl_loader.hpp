#pragma once
// The one GL loader of the program (glad 2, generated at build time), fed by whichever
// context creator is in use.
#include <glad/gl.h>

namespace couette {
// Loads GL through `get_proc` on the current context; throws std::runtime_error on failure or
// when the context is older than 3.3 core.
void load_gl(GLADloadfunc get_proc);
} // namespace couette
