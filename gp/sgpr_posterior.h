// The fitted SGPR predictive model (spec algorithm.md §3): inducing inputs, hyperparameters, the
// factors L, LB and the vector c, the input standardiser, and the cache derived from them that
// makes a query cost O(M D + M^2).
//
//   L = chol(Kuu + jitter I),  A = L^-1 Kuf / sn,  LB = chol(I + A A^T),  c = LB^-1 A y / sn
//   mean(x*)       = (LB^-1 L^-1 k*)^T c                  = k*^T alpha,  alpha = L^-T LB^-T c
//   latent var(x*) = k** - |L^-1 k*|^2 + |LB^-1 L^-1 k*|^2 = k** - k*^T Q k*,
//                    Q = L^-T L^-1 - (LB^-1 L^-1)^T (LB^-1 L^-1)
// with k* = k(Z, x*) (M) on the standardised query. predict() uses alpha and Q (one product of
// the queries' kernel rows with U = [upper triangle of Q, off-diagonal doubled | alpha]);
// predict_reference() follows the first form with triangular solves, for tests. (U is padded
// with zero columns to a multiple of 8 so the means come out of whole vectors.)
//
//   SgprPosterior post;
//   post.reserve(64, 30, 2, false);          // once
//   ... fill the model fields (SgprBound::evaluate does), then post.build_cache();
//   SgprQueryWorkspace ws;
//   ws.reserve(64, 30, 2);
//   post.predict(X, 128, mean, var, true, &ws);   // X (128 x 30) -> mean (128 x 2), var (128)
#pragma once
#include <string>
#include <vector>

#include "core/tensor_file.h"
#include "gp/rbf_kernel.h"
#include "gp/standardizer.h"

// columns of the posterior's U for m inducing inputs: m + out_dim rounded up to whole vectors of 8
inline int u_width(int m, int out_dim) { return (m + out_dim + 7) / 8 * 8; }

// scratch for SgprPosterior::predict, sized once; queries are processed in chunks of kChunk
struct SgprQueryWorkspace {
    static constexpr int kChunk = 64;
    ScaledPoints queries;          // (kChunk x dim)
    std::vector<double> k_star;    // (kChunk x max_m) kernel rows k(x*, Z)
    std::vector<double> product;   // (kChunk x u_width(max_m, out_dim)) k_star U

    void reserve(int max_m, int dim, int out_dim);
};

struct SgprPosterior {
    // sizes (m <= max_m)
    int dim = 0, out_dim = 0, m = 0, max_m = 0;
    // the model
    RbfKernel kernel;
    double log_sn2 = 0.0;
    double jitter = 0.0;        // absolute jitter that was added to Kuu's diagonal
    Standardizer input;         // raw inputs -> standardised inputs
    std::vector<double> Z;      // (m x dim) inducing inputs, standardised
    std::vector<double> L;      // (m x m) chol(Kuu + jitter I), lower, zero above
    std::vector<double> LB;     // (m x m) chol(I + A A^T), lower, zero above
    std::vector<double> c;      // (m x out_dim) LB^-1 A Y / sn
    // derived by build_cache()
    std::vector<double> alpha;        // (m x out_dim) L^-T LB^-T c
    std::vector<double> Linv;         // (m x m) L^-1, lower
    std::vector<double> Q;            // (m x m) symmetric, see above
    std::vector<double> U;            // (m x u_width(m, out_dim)) zero below the diagonal and
                                      // past column m + out_dim
    std::vector<double> query_scale;  // (dim) 1 / (std_d ell_d)
    ScaledPoints inducing;            // Z / ell, both layouts
    std::vector<double> work;         // (m x m) scratch of build_cache

    // sizes everything for up to max_m inducing inputs, with an ARD or a shared-lengthscale
    // kernel; leaves m = 0, log hyperparameters 0 and an identity standardiser (a posterior with
    // m = 0 predicts the prior: mean 0, variance sf2)
    void reserve(int max_m, int dim, int out_dim, bool ard);
    // derives alpha, Linv, Q, U, query_scale and inducing from the model fields
    void build_cache();

    // X (B x dim) raw inputs -> mean (B x out_dim) and variance (B): the latent variance
    // (clamped at 0) plus sn2 when with_noise. No allocation.
    void predict(const double* X, int B, double* mean, double* var, bool with_noise,
                 SgprQueryWorkspace* ws) const;
    // one query by the triangular-solve formulas; allocates (reference for tests)
    void predict_reference(const double* x, double* mean, double* var, bool with_noise) const;

    // entries under prefix: meta (i64: dim, out_dim, m, ard), hyper (f64: log sf2, log ell...,
    // log sn2, jitter), input_mean, input_std (dim), Z, L, LB, c
    void save(const std::string& prefix, TensorFileWriter* writer) const;
    // reads what save wrote into a posterior reserved for the same dim, out_dim and kernel
    // form, with m <= max_m, then builds the cache; unchanged on error
    bool load(const TensorFile& file, const std::string& prefix, std::string* error);
};
