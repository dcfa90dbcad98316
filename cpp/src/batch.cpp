// Batch evaluation of a design template. Paths are resolved once into
// (field, owner, index) references, so a row costs a grasp copy, a few stores
// and validate() before the quality itself. Rows are independent, so workers
// take them from a shared counter: the order in which they finish does not
// change any row's answer.
#include "tgq/batch.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <regex>
#include <set>
#include <thread>
#include <tuple>

#include "tgq/errors.hpp"

namespace tgq {

namespace {

using Ref = DesignTemplate::Ref;

// "fingers[0].dh[1][0]" -> names and indices, in order.
struct Token {
    std::string name;  // empty for an index
    long index = -1;
};

std::vector<Token> tokenize(const std::string& path, const std::string& field) {
    static const std::regex token(R"(([A-Za-z_][A-Za-z0-9_]*)|\[(\d{1,9})\]|\.)");
    std::vector<Token> out;
    auto it = path.cbegin();
    while (it != path.cend()) {
        std::smatch m;
        if (!std::regex_search(it, path.cend(), m, token, std::regex_constants::match_continuous) || m.length(0) == 0)
            throw InvalidInput(field, "a path such as 'fingers[0].max_tensions[1]'", "'" + path + "'");
        if (m[1].matched) out.push_back({m[1].str(), -1});
        else if (m[2].matched) out.push_back({"", std::stol(m[2].str())});
        it += m.length(0);
    }
    return out;
}

// Resolves one path of a valid grasp, or throws naming `field` and the path.
Ref resolve(const Grasp& g, const std::string& path, const std::string& field) {
    const std::vector<Token> t = tokenize(path, field);
    auto fail = [&](const std::string& why) -> Ref {
        throw InvalidInput(field, "a numeric input of this grasp (as tgq.input_paths names them)", "'" + path + "' (" + why + ")");
    };
    auto is_name = [&](std::size_t i, const char* s) { return i < t.size() && t[i].name == s; };
    auto is_index = [&](std::size_t i) { return i < t.size() && t[i].name.empty(); };
    Ref r{Ref::Dh};
    if (is_name(0, "grasp")) {
        if (is_name(1, "torque_scale") && t.size() == 2) return Ref{Ref::TorqueScale};
        if (is_name(1, "torque_origin") && is_index(2) && t.size() == 3 && t[2].index < 3) {
            r.kind = Ref::TorqueOrigin;
            r.row = static_cast<int>(t[2].index);
            return r;
        }
        return fail("grasp has torque_scale and torque_origin[0..2]");
    }
    if (is_name(0, "contacts") && is_index(1) && t.size() == 3) {
        if (t[1].index >= static_cast<long>(g.contacts.size())) return fail("no such contact");
        r.owner = static_cast<int>(t[1].index);
        if (t[2].name == "friction") r.kind = Ref::Friction;
        else if (t[2].name == "torsional_friction") r.kind = Ref::Torsion;
        else return fail("a contact's inputs are friction and torsional_friction");
        return r;
    }
    if (!(is_name(0, "fingers") && is_index(1) && t.size() >= 4 && !t[2].name.empty()))
        return fail("expected fingers[i].<field>[...], contacts[i].<field> or grasp.<field>");
    if (t[1].index >= static_cast<long>(g.fingers.size())) return fail("no such finger");
    r.owner = static_cast<int>(t[1].index);
    const Finger& f = g.fingers[r.owner];
    const std::string& name = t[2].name;
    const long n = f.joints(), l = f.tendons();
    auto matrix = [&](Ref::Kind kind, long rows, long cols) -> Ref {
        if (!(t.size() == 5 && is_index(3) && is_index(4))) return fail(name + " takes two indices");
        if (t[3].index >= rows || t[4].index >= cols) return fail("index out of range");
        r.kind = kind;
        r.row = static_cast<int>(t[3].index);
        r.col = static_cast<int>(t[4].index);
        return r;
    };
    auto vector = [&](Ref::Kind kind, long size) -> Ref {
        if (!(t.size() == 4 && is_index(3))) return fail(name + " takes one index");
        if (t[3].index >= size) return fail("index out of range");
        r.kind = kind;
        r.row = static_cast<int>(t[3].index);
        return r;
    };
    if (name == "dh") return matrix(Ref::Dh, n, 4);
    if (name == "base") return matrix(Ref::Base, 3, 4);  // the last row is [0 0 0 1] by contract
    if (name == "moment_arms") return matrix(Ref::MomentArm, n, l);
    if (name == "posture") return vector(Ref::Posture, n);
    if (name == "max_tensions") return vector(Ref::MaxTension, l);
    if (name == "min_tensions") return vector(Ref::MinTension, l);
    return fail("a finger's inputs are dh, posture, base, moment_arms, max_tensions and min_tensions");
}

void apply(Grasp& g, const Ref& r, double p) {
    // + 0.0 turns a -0 product into +0 and leaves every other value alone.
    const double v = r.coefficient * p + 0.0;
    switch (r.kind) {
        case Ref::TorqueScale: g.torque_scale = v; return;
        case Ref::TorqueOrigin: g.torque_origin[r.row] = v; return;
        case Ref::Friction: g.contacts[r.owner].friction = v; return;
        case Ref::Torsion: g.contacts[r.owner].torsional_friction = v; return;
        default: break;
    }
    Finger& f = g.fingers[r.owner];
    switch (r.kind) {
        case Ref::Dh: f.dh(r.row, r.col) = v; return;
        case Ref::Base: f.base(r.row, r.col) = v; return;
        case Ref::MomentArm: f.moment_arms(r.row, r.col) = v; return;
        case Ref::Posture: f.posture[r.row] = v; return;
        case Ref::MaxTension: f.max_tensions[r.row] = v; return;
        case Ref::MinTension:
            // An absent min_tensions means zeros; a slot into it makes them explicit.
            if (f.min_tensions.size() == 0) f.min_tensions = Eigen::VectorXd::Zero(f.tendons());
            f.min_tensions[r.row] = v;
            return;
        default: return;
    }
}

}  // namespace

DesignTemplate::DesignTemplate(Grasp grasp, std::vector<std::vector<SlotTarget>> slots) : grasp_(std::move(grasp)) {
    validate(grasp_);
    std::set<std::tuple<int, int, int, int>> written;
    slots_.reserve(slots.size());
    for (std::size_t k = 0; k < slots.size(); ++k) {
        std::vector<Ref> refs;
        for (std::size_t j = 0; j < slots[k].size(); ++j) {
            const std::string field = "slots[" + std::to_string(k) + "][" + std::to_string(j) + "]";
            const SlotTarget& s = slots[k][j];
            Ref r = resolve(grasp_, s.path, field + ".path");
            if (!std::isfinite(s.coefficient))
                throw InvalidInput(field + ".coefficient", "a finite number", std::to_string(s.coefficient));
            r.coefficient = s.coefficient;
            if (!written.insert({static_cast<int>(r.kind), r.owner, r.row, r.col}).second)
                throw InvalidInput(field + ".path", "an input no other target writes", "'" + s.path + "' again");
            refs.push_back(r);
        }
        slots_.push_back(std::move(refs));
    }
}

Grasp DesignTemplate::instantiate(const double* parameters) const {
    Grasp g = grasp_;
    for (std::size_t k = 0; k < slots_.size(); ++k)
        for (const Ref& r : slots_[k]) apply(g, r, parameters[k]);
    validate(g);
    return g;
}

BatchResult quality_many(const DesignTemplate& design, const double* parameters, int rows, int cols,
                         const BatchOptions& options) {
    if (cols != design.parameters())
        throw InvalidInput("parameters", std::to_string(design.parameters()) + " columns (one per slot)",
                           std::to_string(cols) + " columns");
    if (rows < 0) throw InvalidInput("parameters", "a number of rows >= 0", std::to_string(rows));
    const std::size_t n = static_cast<std::size_t>(rows);
    BatchResult out;
    out.value.assign(n, std::numeric_limits<double>::quiet_NaN());
    out.force_closure.assign(n, 0);
    out.status.assign(n, RowStatus::Ok);
    out.message.assign(n, std::string());
    out.seconds.assign(n, 0.0);
    out.certified.assign(n, 0);
    if (n == 0) return out;

    QualityOptions certify = options.quality;
    certify.certified = true;
    const bool can_certify = options.certify_on_failure && options.quality.arithmetic == Arithmetic::Float &&
                             !options.quality.certified;

    std::atomic<std::size_t> next{0};
    auto work = [&]() {
        for (std::size_t i = next++; i < n; i = next++) {
            const auto start = std::chrono::steady_clock::now();
            // Every exception stops at its row: one row's failure must neither
            // escape a worker thread nor cost the other rows their answers.
            try {
                const Grasp g = design.instantiate(parameters + i * static_cast<std::size_t>(cols));
                QualityResult r;
                try {
                    r = quality(g, options.quality);
                } catch (const NumericalFailure&) {
                    if (!can_certify) throw;
                    r = quality(g, certify);
                    out.certified[i] = 1;
                }
                out.value[i] = r.value;
                out.force_closure[i] = r.force_closure ? 1 : 0;
            } catch (const InvalidInput& e) {
                out.status[i] = RowStatus::InvalidInput;
                out.message[i] = e.what();
            } catch (const DegenerateInput& e) {
                out.status[i] = RowStatus::DegenerateInput;
                out.message[i] = e.what();
            } catch (const NumericalFailure& e) {
                out.status[i] = RowStatus::NumericalFailure;
                out.message[i] = e.what();
            } catch (const std::exception& e) {
                out.status[i] = RowStatus::OtherError;
                out.message[i] = e.what();
            }
            out.seconds[i] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        }
    };
    // More threads than cores would only time-slice the same rows.
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    unsigned threads = options.threads > 0 ? std::min(static_cast<unsigned>(options.threads), cores) : cores;
    if (threads > n) threads = static_cast<unsigned>(n);
    if (threads == 1) {
        work();
        return out;
    }
    std::vector<std::thread> pool;
    pool.reserve(threads - 1);
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& th : pool) th.join();
    return out;
}

}  // namespace tgq
