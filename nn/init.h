// PyTorch's default initialisation of a Linear layer (kaiming_uniform with a = sqrt(5)):
// W and b uniform in [-1/sqrt(in), 1/sqrt(in)), drawn from core/rng.h, W row by row, then b.
//
//   init_linear_default(W, b, in, out, &rng);
#pragma once
#include "core/rng.h"

// W (out x in), b (out)
void init_linear_default(float* W, float* b, int in, int out, Rng* rng);
