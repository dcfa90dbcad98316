// Batch evaluation: one design family, many parameter vectors. A template is a
// grasp whose numeric inputs are driven by parameter slots; quality_many
// instantiates, validates and evaluates every row of a parameter matrix on a
// few threads, so a design study costs no file text and no Python per design.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "tgq/grasp.hpp"
#include "tgq/quality.hpp"

namespace tgq {

/// One numeric input a slot writes: the input's path as tgq.input_paths
/// names it (e.g. "fingers[0].max_tensions[2]", "fingers[1].dh[2][0]",
/// "fingers[0].base[1][3]", "contacts[0].friction", "grasp.torque_scale"),
/// set to coefficient x parameter.
struct SlotTarget {
    std::string path;
    double coefficient = 1.0;
};

/// A grasp with parameter slots. Slot k (column k of the parameter matrix)
/// writes every one of its targets; fields no slot names keep the grasp's
/// values. A zero product is stored as +0, the bits a file's 0 reads as.
class DesignTemplate {
public:
    /// Resolves every path against `grasp` (which must be valid); throws
    /// tgq::InvalidInput naming "slots[k][t].path" for a path that names no
    /// input of this grasp, a non-finite coefficient, or a field written by
    /// two targets.
    DesignTemplate(Grasp grasp, std::vector<std::vector<SlotTarget>> slots);

    /// Number of parameter slots (columns of a parameter matrix).
    int parameters() const { return static_cast<int>(slots_.size()); }
    const Grasp& grasp() const { return grasp_; }

    /// The grasp of one parameter vector (size parameters()), validated:
    /// throws tgq::InvalidInput naming the offending grasp field.
    Grasp instantiate(const double* parameters) const;

    /// Where a target writes (resolved once, applied per row).
    struct Ref {
        enum Kind { Dh, Posture, Base, MomentArm, MaxTension, MinTension, Friction, Torsion,
                    TorqueScale, TorqueOrigin } kind;
        int owner = -1;  ///< finger or contact index; -1 for grasp-level fields
        int row = 0, col = 0;
        double coefficient = 1.0;
    };

private:
    Grasp grasp_;
    std::vector<std::vector<Ref>> slots_;
};

/// How quality_many evaluates each row.
struct BatchOptions {
    QualityOptions quality;
    /// Float rows whose iteration gives up (tgq::NumericalFailure) are
    /// recomputed certified instead of being reported failed.
    bool certify_on_failure = false;
    /// Worker threads; 0 means one per core (std::thread::hardware_concurrency()).
    /// Never more than the cores or the rows.
    int threads = 0;
};

/// Outcome of one row.
enum class RowStatus { Ok = 0, InvalidInput = 1, DegenerateInput = 2, NumericalFailure = 3, OtherError = 4 };

/// Per-row results of quality_many, all of size rows.
struct BatchResult {
    std::vector<double> value;         ///< quality (N); NaN where the row failed
    std::vector<char> force_closure;   ///< 0 or 1; 0 where the row failed
    std::vector<RowStatus> status;
    std::vector<std::string> message;  ///< the typed error's text, empty when Ok
    std::vector<double> seconds;       ///< wall time of the row's own evaluation
    std::vector<char> certified;       ///< 1 where certify_on_failure recomputed the row
};

/// Quality of every row of `parameters` (rows x template.parameters(),
/// row-major). A row whose grasp is invalid, degenerate or numerically
/// hopeless is reported in status/message, never as a silent 0. Throws
/// tgq::InvalidInput only for a matrix of the wrong width.
BatchResult quality_many(const DesignTemplate& design, const double* parameters, int rows, int cols,
                         const BatchOptions& options = {});

}  // namespace tgq
