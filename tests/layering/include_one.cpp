// Compiled only by the layering.* checks (tests/build_checks.cmake) with the include
// directories of a layer, to show which headers that layer can reach.
#include COUETTE_LAYERING_HEADER
