// tgq_consumer FILE [--exact]: the quality of one grasp file, through the
// installed C++ library. Prints "key value" lines named like the keys of
// `tgq quality --json`, so its answers can be compared with Python's.
#include <cstdio>
#include <cstring>

#include <tgq/tgq.hpp>

int main(int argc, char** argv) {
    const char* path = nullptr;
    bool exact = false;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--exact") == 0) {
            exact = true;
        } else if (!path && argv[i][0] != '-') {
            path = argv[i];
        } else {
            path = nullptr;
            break;
        }
    }
    if (!path) {
        std::fprintf(stderr, "usage: %s FILE [--exact]\n", argv[0]);
        return 2;
    }
    try {
        const tgq::Grasp grasp = tgq::read_grasp(path);
        tgq::QualityOptions options;
        if (exact) options.arithmetic = tgq::Arithmetic::Exact;
        const tgq::QualityResult r = tgq::quality(grasp, options);
        // 17 digits: the double round-trips, so nothing is lost in the comparison.
        std::printf("quality %.17g\n", r.value);
        std::printf("force_closure %s\n", r.force_closure ? "true" : "false");
        if (exact) std::printf("quality_squared_exact %s\n", r.value_squared.c_str());
    } catch (const tgq::Error& e) {
        // The same line as `tgq quality` prints for the same file.
        std::fprintf(stderr, "tgq: error: %s: %s\n", path, e.what());
        return 2;
    }
    return 0;
}
