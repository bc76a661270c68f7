#pragma once
// Numbers in the analysis's sentences (decisions, notes, errors): four significant digits.
#include <cstdio>
#include <string>

namespace gmdem::analysis {

inline std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

}  // namespace gmdem::analysis
