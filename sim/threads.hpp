#pragma once
// How many threads the step uses. The step's results do not depend on the count (see
// World::pair_forces), so this is a matter of speed only.
namespace couette {

// The count that run.threads = 0 means: COUETTE_THREADS when set (CI runs the suite at 1 and
// at 2 threads with it), else every core of the machine.
int default_threads();
// A requested count (0: default_threads()) made concrete, at least 1.
int resolve_threads(int requested);

} // namespace couette
