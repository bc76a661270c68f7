#pragma once
// std::vector storage for the fast kernels' arrays: 64-byte aligned (an AVX-512 vector is one cache line,
// never split), and arrays of 4 MiB or more in transparent huge pages where the kernel offers them
// (madvise; the default "madvise" THP mode of Debian): the 6-layer disc's ~90 MB of bond data would
// otherwise need ~22,000 4-KiB page translations per step, far more than the TLB holds.
#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace gmdem {

template <class T>
struct KernelAllocator {
    using value_type = T;
    static constexpr std::size_t kAlign = 64, kHuge = std::size_t{2} << 20, kHugeFrom = std::size_t{4} << 20;

    KernelAllocator() = default;
    template <class U>
    KernelAllocator(const KernelAllocator<U>&) {}

    T* allocate(std::size_t n) {
        const std::size_t bytes = n * sizeof(T);
        if (bytes >= kHugeFrom) {
            const std::size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
            void* p = std::aligned_alloc(kHuge, rounded);
            if (p == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
            madvise(p, rounded, MADV_HUGEPAGE);  // a hint: without THP the pages are ordinary ones
#endif
            return static_cast<T*>(p);
        }
        return static_cast<T*>(::operator new (bytes, std::align_val_t{kAlign}));
    }
    void deallocate(T* p, std::size_t n) {
        if (n * sizeof(T) >= kHugeFrom)
            std::free(p);
        else
            ::operator delete (p, std::align_val_t{kAlign});
    }
    template <class U>
    bool operator==(const KernelAllocator<U>&) const {
        return true;
    }
};

template <class T>
using KernelVector = std::vector<T, KernelAllocator<T>>;

}  // namespace gmdem
