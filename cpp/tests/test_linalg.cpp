// linalg.hpp's solve_columns: one elimination for many right-hand sides.
// Oracles: the product a X recomputed in rationals must be B exactly; float
// columns must be bit for bit those of one-column solves (the answers the
// fingertip stages had when they solved column by column).
#include <catch2/catch.hpp>

#include <random>
#include <vector>

#include "geometry/linalg.hpp"

using namespace tgq::detail;

TEST_CASE("solve_columns: exact solutions, and per column the one-column answers", "[linalg]") {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-2, 2);
    for (int trial = 0; trial < 200; ++trial) {
        const int n = 1 + trial % 5, m = 1 + (trial / 5) % 7;
        Matrix<double> a(n, n), b(n, m);
        for (auto& x : a.a) x = u(rng);
        for (auto& x : b.a) x = u(rng);
        if (trial % 9 == 0)
            for (int j = 0; j < n; ++j) a(n - 1, j) = 0;  // singular
        // Exact: a X = B exactly, or singular exactly when a row is zero.
        Matrix<Exact> ae(n, n), be(n, m);
        for (std::size_t k = 0; k < a.a.size(); ++k) ae.a[k] = Exact(a.a[k]);
        for (std::size_t k = 0; k < b.a.size(); ++k) be.a[k] = Exact(b.a[k]);
        Matrix<Exact> xe = be;
        const bool ok = solve_columns(ae, xe);
        CHECK(ok == (trial % 9 != 0));
        if (ok)
            for (int i = 0; i < n; ++i)
                for (int q = 0; q < m; ++q) {
                    Exact s(0);
                    for (int j = 0; j < n; ++j) s += ae(i, j) * xe(j, q);
                    CHECK(s == be(i, q));
                }
        // Float: the columns do not interact.
        Matrix<double> x = b;
        double pivot_all = 1;
        REQUIRE(solve_columns(a, x, -1, &pivot_all) == ok);
        if (!ok) continue;
        for (int q = 0; q < m; ++q) {
            std::vector<double> col(n);
            for (int i = 0; i < n; ++i) col[i] = b(i, q);
            double pivot_one = 1;
            REQUIRE(solve(a, col, -1, &pivot_one));
            for (int i = 0; i < n; ++i) CHECK(col[i] == x(i, q));
            CHECK(pivot_one == pivot_all);
        }
    }
}
