// Deterministic random numbers for the Monte Carlo reference: PCG32 (O'Neill 2014, "PCG: A
// family of simple fast space-efficient statistically good algorithms"), the XSH-RR variant
// with 64-bit state, as in pbrt-v4's RNG.
//
// Why PCG: every pixel gets its own stream (the increment), seeded from (seed, pixel index)
// only, so an image is bit-identical whatever the thread count or the order in which threads
// take rows. Streams with different increments are distinct sequences of the same generator.
#pragma once

#include <cstdint>

namespace envlight {

class Pcg32 {
public:
    Pcg32(uint64_t seed, uint64_t stream) { setSequence(seed, stream); }

    void setSequence(uint64_t seed, uint64_t stream) {
        state_ = 0;
        inc_ = (stream << 1u) | 1u;
        next();
        // The stream enters the start state too: streams that differ only in the increment
        // from one common state are known to be correlated.
        state_ += mix(seed ^ mix(stream));
        next();
    }

    uint32_t next() {
        const uint64_t old = state_;
        state_ = old * 6364136223846793005ULL + inc_;
        const uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
        const uint32_t rot = uint32_t(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31u));
    }

    // Uniform in [0, 1): 32 random bits scaled by 2^-32, so never 1 (the samplers rely on it).
    double uniform() { return double(next()) * 0x1p-32; }

    // SplitMix64 finaliser: neighbouring seeds (0, 1, 2...) give unrelated start states.
    static uint64_t mix(uint64_t x) {
        x += 0x9e3779b97f4a7c15ULL;
        x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
        x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
        return x ^ (x >> 31);
    }

private:
    uint64_t state_ = 0, inc_ = 1;
};

// Van der Corput radical inverse in base 2 of i (bit reversal), in [0, 1).
inline double radicalInverse2(uint32_t i) {
    i = (i << 16) | (i >> 16);
    i = ((i & 0x00ff00ffu) << 8) | ((i & 0xff00ff00u) >> 8);
    i = ((i & 0x0f0f0f0fu) << 4) | ((i & 0xf0f0f0f0u) >> 4);
    i = ((i & 0x33333333u) << 2) | ((i & 0xccccccccu) >> 2);
    i = ((i & 0x55555555u) << 1) | ((i & 0xaaaaaaaau) >> 1);
    return double(i) * 0x1p-32;
}

}  // namespace envlight
