#pragma once
// Child job labels: at most kMaxLabelBytes (job-common.schema.json's label maxLength), cut at a UTF-8
// character boundary so the label stays valid text.
#include <cstddef>
#include <string>

namespace gmdem::analysis {

inline constexpr std::size_t kMaxLabelBytes = 200;

inline std::string child_label(std::string label) {
    if (label.size() <= kMaxLabelBytes) return label;
    std::size_t n = kMaxLabelBytes;
    while (n > 0 && (static_cast<unsigned char>(label[n]) & 0xC0) == 0x80) --n;  // label[n] starts the cut
    label.resize(n);
    return label;
}

}  // namespace gmdem::analysis
