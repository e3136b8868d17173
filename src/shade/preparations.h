// shade/preparations.h: how many times prepare_lighting (shade/lighting.cpp)
// has run in this process. A bake prepares its lighting once, for every stage
// and pass that lights (the shade, the rays, the fit, the error measurement,
// each refinement pass); tests/bake/test_bake_engine.cpp counts with this.
// Internal.
#pragma once

#include <cstdint>

namespace litbake::detail {

std::uint64_t lighting_preparations();

}  // namespace litbake::detail
