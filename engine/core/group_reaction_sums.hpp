#pragma once
// The reaction of each kinematic group (grips, clamp): the sum of its members' forces, in an order fixed by
// the sphere numbering alone. Members are split into windows of kWindowSpheres consecutive sphere indices;
// each window's members are summed left to right, then the windows left to right. Any thread may sum any
// window once its members' forces are final, in any order: the total is the same number on any thread count
// and any cut of the pass (the slot kernels sum the windows inside a thread's range in the parallel pass,
// from that core's cache, the rest after it; the reference kernel sums all after its force loop).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/core/vec3.hpp"

namespace gmdem {

class GroupReactionSums {
  public:
    static constexpr std::size_t kWindowSpheres = 512;

    // group[i]: sphere i's kinematic group (0 free), groups: the largest group number.
    void init(const std::vector<std::uint8_t>& group, std::size_t groups) {
        groups_ = groups;
        n_ = group.size();
        windows_ = (group.size() + kWindowSpheres - 1) / kWindowSpheres;
        offset_.assign(windows_ * groups_ + 1, 0);  // CSR over (window, group), window-major
        members_.clear();
        for (std::size_t w = 0; w < windows_; ++w)
            for (std::size_t g = 1; g <= groups_; ++g) {
                for (std::size_t i = w * kWindowSpheres; i < std::min(group.size(), (w + 1) * kWindowSpheres);
                     ++i)
                    if (group[i] == g) members_.push_back(static_cast<std::uint32_t>(i));
                offset_[w * groups_ + g] = static_cast<std::uint32_t>(members_.size());
            }
        partial_.assign(windows_ * groups_, Vec3{});
        with_members_.clear();
        for (std::size_t w = 0; w < windows_; ++w)
            if (offset_[(w + 1) * groups_] > offset_[w * groups_])
                with_members_.push_back(static_cast<std::uint32_t>(w));
    }

    std::size_t windows() const { return windows_; }
    // The windows holding a member of some group, ascending.
    const std::vector<std::uint32_t>& windows_with_members() const { return with_members_; }
    // The windows with members whose spheres all lie in [i0, i1).
    std::vector<std::uint32_t> windows_inside(std::size_t i0, std::size_t i1) const {
        std::vector<std::uint32_t> out;
        for (std::uint32_t w : with_members_)
            if (w * kWindowSpheres >= i0 && std::min(n_, (w + 1) * kWindowSpheres) <= i1) out.push_back(w);
        return out;
    }
    static std::size_t window_of(std::size_t sphere) { return sphere / kWindowSpheres; }

    // Sums window w's members of every group from the forces (three independent left-to-right sums).
    void sum_window(std::size_t w, const double* fx, const double* fy, const double* fz) {
        for (std::size_t g = 1; g <= groups_; ++g) {
            const std::size_t k = w * groups_ + g - 1;
            double sx = 0, sy = 0, sz = 0;
            for (std::uint32_t e = offset_[k]; e < offset_[k + 1]; ++e) {
                const std::uint32_t i = members_[e];
                sx += fx[i];
                sy += fy[i];
                sz += fz[i];
            }
            partial_[k] = Vec3{sx, sy, sz};
        }
    }

    // Group g's reaction: its windows' sums, left to right (every window with members summed this step).
    Vec3 total(std::size_t g) const {
        double sx = 0, sy = 0, sz = 0;
        for (std::uint32_t w : with_members_) {
            const Vec3& s = partial_[w * groups_ + g - 1];
            sx += s.x;
            sy += s.y;
            sz += s.z;
        }
        return Vec3{sx, sy, sz};
    }

    std::size_t memory_bytes() const {
        return members_.capacity() * sizeof(std::uint32_t) + offset_.capacity() * sizeof(std::uint32_t) +
               partial_.capacity() * sizeof(Vec3) + with_members_.capacity() * sizeof(std::uint32_t);
    }

  private:
    std::size_t groups_ = 0, windows_ = 0, n_ = 0;
    std::vector<std::uint32_t> members_;       // by window, then group, ascending index
    std::vector<std::uint32_t> offset_;        // (window, group) -> members_ range (group 1-based)
    std::vector<Vec3> partial_;                // per (window, group): this step's sum
    std::vector<std::uint32_t> with_members_;  // windows with any member
};

}  // namespace gmdem
