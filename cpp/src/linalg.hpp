// Small dense linear algebra over any number type (private). Eigen is used
// for the double-only kinematics; these routines exist because the exact
// twin needs the same elimination on GMP rationals, with pivots chosen the
// same way in both (largest magnitude), so both paths take the same branches
// whenever the float path is well conditioned.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "number.hpp"

namespace tgq::detail {

template <class NT>
struct Matrix {
    int rows = 0, cols = 0;
    std::vector<NT> a;
    Matrix() = default;
    Matrix(int r, int c) : rows(r), cols(c), a(static_cast<std::size_t>(r) * c, NT(0)) {}
    NT& operator()(int i, int j) { return a[static_cast<std::size_t>(i) * cols + j]; }
    const NT& operator()(int i, int j) const { return a[static_cast<std::size_t>(i) * cols + j]; }
};

template <class NT>
double max_magnitude(const Matrix<NT>& m) {
    double s = 0;
    for (const auto& x : m.a) s = std::max(s, Num<NT>::magnitude(x));
    return s;
}

/// Reduced row echelon form in place; returns the pivot columns. Entries
/// whose magnitude is below eps * max|entry| count as zero on the float path.
template <class NT>
std::vector<int> rref(Matrix<NT>& m) {
    const double scale = max_magnitude(m);
    std::vector<int> pivots;
    int r = 0;
    for (int c = 0; c < m.cols && r < m.rows; ++c) {
        int best = -1;
        double best_mag = 0;
        for (int i = r; i < m.rows; ++i) {
            if (Num<NT>::sign(m(i, c), scale) == 0) continue;
            const double mag = Num<NT>::magnitude(m(i, c));
            if (best < 0 || mag > best_mag) { best = i; best_mag = mag; }
        }
        if (best < 0) {
            if (!Num<NT>::exact) for (int i = r; i < m.rows; ++i) m(i, c) = NT(0);
            continue;
        }
        if (best != r) for (int j = 0; j < m.cols; ++j) std::swap(m(r, j), m(best, j));
        const NT inv = NT(1) / m(r, c);
        for (int j = c; j < m.cols; ++j) m(r, j) *= inv;
        for (int i = 0; i < m.rows; ++i) {
            if (i == r || m(i, c) == NT(0)) continue;
            const NT f = m(i, c);
            for (int j = c; j < m.cols; ++j) m(i, j) -= f * m(r, j);
            m(i, c) = NT(0);
        }
        pivots.push_back(c);
        ++r;
    }
    return pivots;
}

/// A basis of the null space {x : m x = 0}, one vector per free column.
template <class NT>
std::vector<std::vector<NT>> null_space(Matrix<NT> m) {
    const std::vector<int> piv = rref(m);
    std::vector<bool> is_pivot(m.cols, false);
    for (int c : piv) is_pivot[c] = true;
    std::vector<std::vector<NT>> basis;
    for (int f = 0; f < m.cols; ++f) {
        if (is_pivot[f]) continue;
        std::vector<NT> x(m.cols, NT(0));
        x[f] = NT(1);
        for (std::size_t k = 0; k < piv.size(); ++k) x[piv[k]] = -m(static_cast<int>(k), f);
        basis.push_back(std::move(x));
    }
    return basis;
}

template <class NT>
int rank(Matrix<NT> m) {
    return static_cast<int>(rref(m).size());
}

/// Solves the square system a x = b; returns false when a is singular.
/// Float path: a pivot within eps * scale of zero counts as zero; `scale`
/// defaults to max|a|, but a caller solving a sub-block must pass the scale
/// of the whole matrix, or rounding residue would pass for a pivot.
template <class NT>
bool solve(Matrix<NT> a, std::vector<NT>& b, double scale = -1) {
    const int n = a.rows;
    if (scale < 0) scale = max_magnitude(a);
    for (int c = 0; c < n; ++c) {
        int best = -1;
        double best_mag = 0;
        for (int i = c; i < n; ++i) {
            if (Num<NT>::sign(a(i, c), scale) == 0) continue;
            const double mag = Num<NT>::magnitude(a(i, c));
            if (best < 0 || mag > best_mag) { best = i; best_mag = mag; }
        }
        if (best < 0) return false;
        if (best != c) {
            for (int j = 0; j < n; ++j) std::swap(a(c, j), a(best, j));
            std::swap(b[c], b[best]);
        }
        for (int i = c + 1; i < n; ++i) {
            if (a(i, c) == NT(0)) continue;
            const NT f = a(i, c) / a(c, c);
            for (int j = c; j < n; ++j) a(i, j) -= f * a(c, j);
            b[i] -= f * b[c];
        }
    }
    for (int i = n - 1; i >= 0; --i) {
        NT s = b[i];
        for (int j = i + 1; j < n; ++j) s -= a(i, j) * b[j];
        b[i] = s / a(i, i);
    }
    return true;
}

}  // namespace tgq::detail
