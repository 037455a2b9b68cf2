// Sinusoidal embedding of a (diffusion) step index, as in spec/algorithm.md section 2:
// half = dim / 2, freq_j = exp(-j ln(10000) / (half - 1)) for j = 0..half-1,
// out = [sin(t freq_0) .. sin(t freq_{half-1}) | cos(t freq_0) .. cos(t freq_{half-1})].
// Computed in double, rounded to float. It has no parameters and no backward pass.
//
//   float steps[3] = {0, 1, 4};
//   float emb[3 * 16];
//   sinusoidal_embedding(steps, 3, 16, emb);
#pragma once

// out (B x dim) from steps (B); dim even and >= 4
void sinusoidal_embedding(const float* steps, int B, int dim, float* out);
