#pragma once
// How the slot kernels keep each bond's state: per flat slot of the slot layout (slot_layout.hpp), as the
// law's State, or for the laws the AVX-512 kernel covers, in the arrays that kernel loads 8 lanes at a time.
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "engine/core/aligned_vector.hpp"
#include "engine/core/bond_law_cohesive_brittle.hpp"
#include "engine/core/bond_law_elastoplastic.hpp"
#include "engine/core/bond_status.hpp"
#include "engine/core/slot_layout.hpp"
#include "engine/core/vec3.hpp"

namespace gmdem {

// Per-slot bond states of the slot kernels: an array of the law's State (any law), or for the laws with an
// AVX-512 kernel (the paper's brittle law, the elastoplastic law) the shear force as a 3-vector array in the
// layout's [chunk][slot][x|y|z][lane] order, the status as bytes and the plastic elongation as doubles, which
// the kernels load 8 at a time.
template <class State>
struct SlotStates {
    KernelVector<State> s;
    void assign(std::size_t n) { s.assign(n, State{}); }
    State get(std::size_t i) const { return s[i]; }
    void set(std::size_t i, const State& v) { s[i] = v; }
    std::size_t memory_bytes() const { return s.capacity() * sizeof(State); }
};

// Slot i's 3-vector in an array of the layout's [chunk][slot][x|y|z][lane] order.
inline Vec3 slot_vec3(const KernelVector<double>& a, std::size_t i) {
    const std::size_t v = SlotLayout::vec3_of_slot(i);
    return {a[v], a[v + 8], a[v + 16]};
}
inline void set_slot_vec3(KernelVector<double>& a, std::size_t i, const Vec3& x) {
    const std::size_t v = SlotLayout::vec3_of_slot(i);
    a[v] = x.x;
    a[v + 8] = x.y;
    a[v + 16] = x.z;
}

// The shear history and status of a slot, as the AVX-512 kernels read them.
struct SlotShearStatus {
    KernelVector<double> shear;
    KernelVector<std::uint8_t> status;
    void assign(std::size_t n) {
        shear.assign(3 * n, 0);
        status.assign(n, static_cast<std::uint8_t>(BondStatus::Bonded));
    }
    template <class State>
    void get(std::size_t i, State& st) const {
        st.shear_force = slot_vec3(shear, i);
        st.status = static_cast<BondStatus>(status[i]);
    }
    template <class State>
    void set(std::size_t i, const State& st) {
        set_slot_vec3(shear, i, st.shear_force);
        status[i] = static_cast<std::uint8_t>(st.status);
    }
    std::size_t memory_bytes() const { return shear.capacity() * sizeof(double) + status.capacity(); }
};

template <>
struct SlotStates<CohesiveBrittleLaw<false>::State> : SlotShearStatus {
    using State = CohesiveBrittleLaw<false>::State;
    State get(std::size_t i) const {
        State st;
        SlotShearStatus::get(i, st);
        return st;
    }
    void set(std::size_t i, const State& st) { SlotShearStatus::set(i, st); }
};

template <>
struct SlotStates<ElastoplasticLaw::State> : SlotShearStatus {
    using State = ElastoplasticLaw::State;
    KernelVector<double> plastic;  // plastic elongation u_p [m]
    void assign(std::size_t n) {
        SlotShearStatus::assign(n);
        plastic.assign(n, 0);
    }
    State get(std::size_t i) const {
        State st;
        SlotShearStatus::get(i, st);
        st.plastic_elongation_m = plastic[i];
        return st;
    }
    void set(std::size_t i, const State& st) {
        SlotShearStatus::set(i, st);
        plastic[i] = st.plastic_elongation_m;
    }
    std::size_t memory_bytes() const {
        return SlotShearStatus::memory_bytes() + plastic.capacity() * sizeof(double);
    }
};

template <>
struct SlotStates<CohesiveBrittleLaw<true>::State> : SlotShearStatus {
    using State = CohesiveBrittleLaw<true>::State;
    KernelVector<double> moment;  // the bond moment [N m], a 3-vector in the shear force's layout
    void assign(std::size_t n) {
        SlotShearStatus::assign(n);
        moment.assign(3 * n, 0);
    }
    State get(std::size_t i) const {
        State st;
        SlotShearStatus::get(i, st);
        st.moment = slot_vec3(moment, i);
        return st;
    }
    void set(std::size_t i, const State& st) {
        SlotShearStatus::set(i, st);
        set_slot_vec3(moment, i, st.moment);
    }
    std::size_t memory_bytes() const {
        return SlotShearStatus::memory_bytes() + moment.capacity() * sizeof(double);
    }
};

// The AVX-512 kernel a law runs on (bond_kernel_avx512.cpp): the paper's brittle law (with or without
// moments) and the elastoplastic law, each with the wrappers that only change its constants (rate dependence,
// anisotropy).
enum class SimdLaw { None, Brittle, BrittleMoments, Elastoplastic };
template <class Law>
inline constexpr SimdLaw simd_law_of =
    (std::is_same_v<Law, CohesiveBrittleLaw<false>> ||
     std::is_base_of_v<CohesiveBrittleLaw<false>,
                       Law>)&&std::is_same_v<typename Law::State, CohesiveBrittleLaw<false>::State>&& std::
            is_same_v<typename Law::Constants, CohesiveBrittleLaw<false>::Constants>
        ? SimdLaw::Brittle
    : std::is_same_v<Law, CohesiveBrittleLaw<true>> ? SimdLaw::BrittleMoments
    : (std::is_same_v<Law, ElastoplasticLaw> || std::is_base_of_v<ElastoplasticLaw, Law>)&&std::is_same_v<
          typename Law::State, ElastoplasticLaw::State>&& std::is_same_v<typename Law::Constants,
                                                                         ElastoplasticLaw::Constants>
        ? SimdLaw::Elastoplastic
        : SimdLaw::None;

}  // namespace gmdem
