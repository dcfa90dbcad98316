// Small dense linear algebra over any number type (private). Eigen is used
// for the double-only kinematics; these routines exist because the exact
// twin needs the same elimination on GMP rationals, with pivots chosen the
// same way in both (largest magnitude), so both paths take the same branches
// whenever the float path is well conditioned.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "geometry/number.hpp"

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

/// The null-space basis of a reduced matrix m whose row k has its pivot 1
/// in column pivots[k] (and 0 in every other pivot column): one vector per
/// free column f, x_f = 1 and x_{pivots[k]} = -m(k, f).
template <class NT>
std::vector<std::vector<NT>> null_basis(const Matrix<NT>& m, const std::vector<int>& pivots) {
    std::vector<bool> is_pivot(m.cols, false);
    for (int c : pivots) is_pivot[c] = true;
    std::vector<std::vector<NT>> basis;
    for (int f = 0; f < m.cols; ++f) {
        if (is_pivot[f]) continue;
        std::vector<NT> x(m.cols, NT(0));
        x[f] = NT(1);
        for (std::size_t k = 0; k < pivots.size(); ++k) x[pivots[k]] = -m(static_cast<int>(k), f);
        basis.push_back(std::move(x));
    }
    return basis;
}

/// A basis of the null space {x : m x = 0}, one vector per free column.
template <class NT>
std::vector<std::vector<NT>> null_space(Matrix<NT> m) {
    const std::vector<int> piv = rref(m);
    return null_basis(m, piv);
}

/// A basis of the null space {x : m x = 0} by Gauss-Jordan elimination with
/// complete pivoting: each pivot is the largest remaining entry of any free
/// column, so the pivot columns form a well-conditioned block whenever m is
/// well conditioned, and the basis vectors (one per free column, as
/// null_space's) carry no more than that block's condition number. Taking
/// the columns in order, as null_space does, can pick a nearly singular
/// block out of a well-conditioned m: a 5-joint finger whose first three
/// joint axes are nearly coplanar (Jacobian condition 5, its first three
/// columns 6e8) gave balance rows with entries of 2.6e6 and a float
/// fingertip set 2e-8 of its size off the exact one. `pivots`, when given,
/// receives the pivot columns (as many as m's rank), in the order taken.
template <class NT>
std::vector<std::vector<NT>> null_space_pivoted(Matrix<NT> m, std::vector<int>* pivots = nullptr) {
    const double scale = max_magnitude(m);
    std::vector<char> is_pivot(m.cols, 0);
    std::vector<int> pivot_col;  // the pivot column of each reduced row
    for (int r = 0; r < m.rows; ++r) {
        int bi = -1, bc = -1;
        double best = 0;
        for (int i = r; i < m.rows; ++i)
            for (int c = 0; c < m.cols; ++c) {
                if (is_pivot[c] || Num<NT>::sign(m(i, c), scale) == 0) continue;
                const double mag = Num<NT>::magnitude(m(i, c));
                if (bi < 0 || mag > best) { bi = i; bc = c; best = mag; }
            }
        if (bi < 0) break;  // the remaining rows are zero (float: to eps * scale)
        if (bi != r) for (int j = 0; j < m.cols; ++j) std::swap(m(r, j), m(bi, j));
        const NT inv = NT(1) / m(r, bc);
        for (int j = 0; j < m.cols; ++j) m(r, j) *= inv;
        for (int i = 0; i < m.rows; ++i) {
            if (i == r || m(i, bc) == NT(0)) continue;
            const NT f = m(i, bc);
            for (int j = 0; j < m.cols; ++j) m(i, j) -= f * m(r, j);
            m(i, bc) = NT(0);
        }
        is_pivot[bc] = 1;
        pivot_col.push_back(bc);
    }
    if (pivots) *pivots = pivot_col;
    return null_basis(m, pivot_col);
}

template <class NT>
int rank(Matrix<NT> m) {
    return static_cast<int>(rref(m).size());
}

/// Solves a X = B for every column of B (a n x n, B n x m) with one
/// elimination of a: returns false when a is singular (B is then
/// unspecified). Each column goes through the same operations, in the same
/// order, as a call of solve on it alone, so the answers are those of m
/// calls to the last bit; the exact fingertip stages solved one 3x3 or
/// rank x rank system per tendon, each time eliminating it anew in rationals.
/// Float path: a pivot within eps * scale of zero counts as zero; `scale`
/// defaults to max|a|, but a caller solving a sub-block must pass the scale
/// of the whole matrix, or rounding residue would pass for a pivot.
/// `smallest_pivot`, when given, is lowered to the smallest pivot over scale.
template <class NT>
bool solve_columns(Matrix<NT> a, Matrix<NT>& b, double scale = -1, double* smallest_pivot = nullptr) {
    const int n = a.rows, m = b.cols;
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
        if (smallest_pivot) *smallest_pivot = std::min(*smallest_pivot, best_mag / scale);
        if (best != c) {
            for (int j = 0; j < n; ++j) std::swap(a(c, j), a(best, j));
            for (int q = 0; q < m; ++q) std::swap(b(c, q), b(best, q));
        }
        for (int i = c + 1; i < n; ++i) {
            if (a(i, c) == NT(0)) continue;
            const NT f = a(i, c) / a(c, c);
            for (int j = c; j < n; ++j) a(i, j) -= f * a(c, j);
            for (int q = 0; q < m; ++q) b(i, q) -= f * b(c, q);
        }
    }
    for (int q = 0; q < m; ++q)
        for (int i = n - 1; i >= 0; --i) {
            NT s = b(i, q);
            for (int j = i + 1; j < n; ++j) s -= a(i, j) * b(j, q);
            b(i, q) = s / a(i, i);
        }
    return true;
}

/// Solves the square system a x = b (solve_columns with one column);
/// returns false when a is singular.
template <class NT>
bool solve(Matrix<NT> a, std::vector<NT>& b, double scale = -1, double* smallest_pivot = nullptr) {
    Matrix<NT> col(a.rows, 1);
    for (int i = 0; i < a.rows; ++i) col(i, 0) = std::move(b[i]);
    const bool ok = solve_columns(std::move(a), col, scale, smallest_pivot);
    for (int i = 0; i < col.rows; ++i) b[i] = std::move(col(i, 0));
    return ok;
}

/// y = M x for one fixed M and many x. Exact: M is held as integers over
/// one denominator and each x is brought to its own common denominator, so
/// a product costs integer multiply-adds and one reduction per entry of y,
/// not a reduced rational product per term (the 2N fingertip set's 43
/// forces took 4 ms as Gmpq sums).
template <class NT>
class MatVec {
public:
    explicit MatVec(const Matrix<NT>& m) : m_(m) {}
    /// y[0, rows) = M x[0, cols)
    void operator()(const NT* x, NT* y) const {
        for (int i = 0; i < m_.rows; ++i) {
            y[i] = NT(0);
            for (int j = 0; j < m_.cols; ++j) y[i] += m_(i, j) * x[j];
        }
    }

private:
    Matrix<NT> m_;
};

template <>
class MatVec<Exact> {
public:
    explicit MatVec(const Matrix<Exact>& m) : rows_(m.rows), cols_(m.cols), num_(m.a.size()) {
        mpz_set_ui(den_.get(), 1);
        for (const auto& v : m.a) lcm_into(den_, mpq_denref(v.mpq()));
        for (std::size_t e = 0; e < m.a.size(); ++e) to_multiple(num_[e], m.a[e], den_);
    }
    void operator()(const Exact* x, Exact* y) const {
        Z dx, acc;
        mpz_set_ui(dx.get(), 1);
        for (int j = 0; j < cols_; ++j) lcm_into(dx, mpq_denref(x[j].mpq()));
        std::vector<Z> xi(cols_);
        for (int j = 0; j < cols_; ++j) to_multiple(xi[j], x[j], dx);
        Z den;
        mpz_mul(den.get(), den_.get(), dx.get());
        for (int i = 0; i < rows_; ++i) {
            mpz_set_ui(acc.get(), 0);
            for (int j = 0; j < cols_; ++j) mpz_addmul(acc.get(), num_[i * cols_ + j].get(), xi[j].get());
            mpq_ptr q = y[i].mpq();
            mpq_set_num(q, acc.get());
            mpq_set_den(q, den.get());
            mpq_canonicalize(q);
        }
    }

private:
    int rows_, cols_;
    Z den_;
    std::vector<Z> num_;  // row-major, times den_
};

}  // namespace tgq::detail
