// Regression losses with mean reduction over all n elements, value and gradient in one call
// (torch's F.mse_loss and F.huber_loss / F.smooth_l1_loss with beta = delta = 1).
//
//   const float loss = huber_loss(q, target, B, 1.0f, dq);   // dq = d loss / d q
//
// The sum is accumulated in double. grad (n), when not null, is written (not accumulated).
#pragma once

// mean (pred - target)^2;  grad = 2 (pred - target) / n.  pred, target, grad (n)
float mse_loss(const float* pred, const float* target, int n, float* grad);

// mean of h(d), d = pred - target: h = d^2 / 2 if |d| < delta, else delta (|d| - delta / 2);
// grad = d / n if |d| <= delta, else delta sign(d) / n.  pred, target, grad (n)
float huber_loss(const float* pred, const float* target, int n, float delta, float* grad);
