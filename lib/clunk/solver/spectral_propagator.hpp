// Moved to clunk/model/spectral_propagator.hpp (the closed form of a configuration belongs to the model
// layer, below both the solver and the solution); this header keeps old includes working.
#pragma once

#include "clunk/model/spectral_propagator.hpp"
