// Result types shared by the stages: 3-D polytopes (force sets) and the
// choice of arithmetic.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace tgq {

/// Which number type a computation runs in. Both run the same code.
enum class Arithmetic {
    Float,  ///< double with relative tolerances
    Exact,  ///< GMP rationals from the once-rounded inputs on (see the spec)
};

/// A convex polytope in R^3 of any dimension 0..3 (dimension -1: empty).
/// Faces are merged (true, planar) faces, each a vertex loop that runs
/// counter-clockwise seen from outside; `normals`/`offsets` hold one
/// outward halfspace n.x <= b per face, n of unit length. Lower-dimensional
/// sets have no faces (their halfspace description is internal).
struct Polytope3 {
    int dimension = -1;
    Eigen::MatrixX3d vertices;               ///< m x 3, the extreme points
    std::vector<std::vector<int>> faces;     ///< vertex indices per face
    Eigen::MatrixX3d normals;                ///< one unit outward normal per face
    Eigen::VectorXd offsets;                 ///< n.x <= offset per face
    /// Exact vertex coordinates as "p/q" strings (Exact arithmetic only).
    std::vector<std::array<std::string, 3>> exact_vertices;
};

}  // namespace tgq
