// Dense row-major float32 matrices: Mat owns its storage, MatView is a window into one.
//
// Element (r, c) of a view is data[r * ld + c], ld >= cols. A Mat's ld equals its cols.
//
//   Mat x(128, 32);                    // (128 x 32), zeros
//   MatView top = x.view().rows(0, 64); // (64 x 32), the first 64 rows
//   top(3, 5) = 1.0f;
//   gemm_nt(y.rows(), y.cols(), x.cols(), x.data(), x.ld(), w.data(), w.ld(), y.data(), y.ld(), false);
#pragma once
#include <cstddef>
#include <vector>

struct MatView {
    float* data = nullptr;
    int rows = 0, cols = 0, ld = 0;

    float& operator()(int r, int c) const { return data[size_t(r) * ld + c]; }
    float* row(int r) const { return data + size_t(r) * ld; }
    // rows [first, first + count)
    MatView rows_range(int first, int count) const { return {row(first), count, cols, ld}; }
};

class Mat {
public:
    Mat() = default;
    Mat(int rows, int cols) { resize(rows, cols); }

    // (rows x cols), contents zeroed; storage is only reallocated when it must grow
    void resize(int rows, int cols) {
        rows_ = rows;
        cols_ = cols;
        buf_.assign(size_t(rows) * cols, 0.0f);
    }

    int rows() const { return rows_; }
    int cols() const { return cols_; }
    int ld() const { return cols_; }
    size_t size() const { return size_t(rows_) * cols_; }
    float* data() { return buf_.data(); }
    const float* data() const { return buf_.data(); }
    float* row(int r) { return buf_.data() + size_t(r) * cols_; }
    const float* row(int r) const { return buf_.data() + size_t(r) * cols_; }
    float& operator()(int r, int c) { return buf_[size_t(r) * cols_ + c]; }
    float operator()(int r, int c) const { return buf_[size_t(r) * cols_ + c]; }
    MatView view() { return {buf_.data(), rows_, cols_, cols_}; }

private:
    std::vector<float> buf_;
    int rows_ = 0, cols_ = 0;
};
